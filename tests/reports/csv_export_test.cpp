// SPDX-License-Identifier: MIT
// The CSV export of a run record: the stored words as text, and the simulator's truth as stored.
#include "reports/csv_export.hpp"

#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "analysis/run_record.hpp"
#include "common/file_text.hpp"
#include "run_process.hpp"
#include "store/run_store.hpp"
#include "synthetic_run.hpp"

using namespace hh;
using hh::test::TempDir;

TEST_CASE("the CSV export writes every table from the run record", "[reports][csv]") {
  TempDir dir;
  {
    store::RunStore s = store::RunStore::create(dir.path() + "/run", false);
    hh::test::fill(s, hh::test::sensor_truth(), "{}");
    store::SetpointRecord null_point;
    null_point.index = s.committed_setpoints();
    null_point.step_index = 9;
    null_point.step_kind = store::StepKind::null_field;
    null_point.role = store::SetpointRole::check;
    s.commit_setpoint(null_point, {}, {}, {}, Eigen::Vector3d(1, 2, 3));
  }
  const store::RunStore s = store::RunStore::open(dir.path() + "/run");
  const analysis::RunRecord record = analysis::load_run(s);
  const auto files = reports::export_csv(record, dir.path() + "/csv");
  CHECK(files.size() == 7);
  const std::string setpoints = hh::read_text_file(dir.path() + "/csv/setpoints.csv");
  CHECK_THAT(setpoints, Catch::Matchers::StartsWith("setpoint,step_index,step_kind,role,"));
  CHECK_THAT(setpoints, Catch::Matchers::Contains("\n0,0,ambient_check,ambient,"));
  CHECK_THAT(setpoints, Catch::Matchers::Contains("\n1,0,sphere_sweep,holdout,"));
  CHECK_THAT(setpoints, Catch::Matchers::Contains("\n323,9,null,check,"));
  CHECK_THAT(hh::read_text_file(dir.path() + "/csv/samples.csv"),
             Catch::Matchers::Contains(",rm3100,") && Catch::Matchers::Contains(",0,fit,"));
  // truth.csv holds the sim_truth rows exactly as run.sqlite does.
  std::string expected = "key,json\n";
  for (const auto& [key, json] : s.truth()) expected += key + "," + reports::csv_field(json) + "\n";
  CHECK(hh::read_text_file(dir.path() + "/csv/truth.csv") == expected);
  CHECK(hh::read_text_file(dir.path() + "/csv/true_fields.csv") ==
        "setpoint,true_x_uT,true_y_uT,true_z_uT\n323,1,2,3\n");
}
