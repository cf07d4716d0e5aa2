// SPDX-License-Identifier: MIT
#pragma once
// The scalar (total-field) reference of a campaign ([campaign.reference]): opened with the rig, before any run
// directory exists, and read over every set point's dwell. In the lab it is the instrument on its serial line;
// with --sim it is simulated beside the simulated cage, reading |B_true| at the cage centre (where the coil
// matrix is defined), each reading integrated over 0.2 s around instants spread over the dwell, with the noise of the
// spec: a lab spec (serial:...&sigma_nT=S) becomes a simulated instrument of noise S, so that a lab scenario runs
// unchanged in simulation; a sim spec (sim?noise_nT=N&seed=K) in the lab is refused.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "runner/campaign_runner.hpp"
#include "scenarios/scenario.hpp"
#include "sensors/scalar_reference.hpp"
#include "store/records.hpp"

namespace hh::runner {

class Rig;

// Where the simulated instrument's readings fall: `readings` instants evenly over the last dwell.
class DwellInstants {
 public:
  void start(double t_start_s, double t_end_s, int readings);
  [[nodiscard]] double next();
  [[nodiscard]] double spacing_s() const;

 private:
  double t0_ = 0, t1_ = 0;
  int n_ = 1, k_ = 0;
};

struct CampaignReference {
  std::unique_ptr<sensors::ScalarReference> instrument;
  scenarios::ReferencePlan plan;
  std::string connection;  // as used: the simulated one's spec in --sim
  DwellInstants instants;
};

// The plan's spec, parsed and checked: hh::InputError naming the scenario's file, line and key for a malformed
// spec, or a sim spec in the lab. Called before anything is built or energised.
[[nodiscard]] sensors::ScalarReferenceSpec campaign_reference_spec(const scenarios::ReferencePlan& plan, bool sim);

// The instrument (InputError as campaign_reference_spec; hh::HardwareError when it cannot be opened).
// `factory` (tests) replaces the instrument.
[[nodiscard]] std::unique_ptr<CampaignReference> open_campaign_reference(const scenarios::ReferencePlan& plan,
                                                                         bool sim, std::uint64_t seed, Rig& rig,
                                                                         const ReferenceFactory& factory);

// The plan's number of readings over the dwell that ran from t_start_s to t_end_s, averaged; σ of the mean
// from the larger of the stated σ and the readings' own scatter. hh::HardwareError from the instrument.
[[nodiscard]] store::ReferenceRecord read_reference(CampaignReference& reference, int setpoint, double t_start_s,
                                                    double t_end_s, double now_s);

}  // namespace hh::runner
