// SPDX-License-Identifier: MIT
#pragma once
// A magnetometer as the reference of `harness characterize`: its readings mapped into the cage frame by a
// calibration made independently of the cage being characterised (a certificate, or in simulation the chip's
// true parameters). A calibration fitted against this cage's own commanded fields would only give its
// configured model back.
#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "cage/characterization.hpp"
#include "sensors/magnetometer.hpp"

namespace hh::runner {

struct ReferenceCalibration {
  Eigen::Matrix3d Kc = Eigen::Matrix3d::Identity();  // h_cage = Kc·raw + bc
  Eigen::Vector3d bc = Eigen::Vector3d::Zero();
  std::string source;
};

// FILE holds JSON: "Kc" (3 rows) and "bc" (3, µT) at the top level (as `harness calibrate --json` writes), or a
// campaign's results.json, whose vector calibration of `sensor` is used (sensors.<sensor>.calibration.vector).
// Read by calib_io::load_calibration; hh::InputError names what is missing.
[[nodiscard]] ReferenceCalibration load_reference_calibration(const std::filesystem::path& file,
                                                              const std::string& sensor);

class MagnetometerReference final : public cage::FieldReference {
 public:
  MagnetometerReference(sensors::Magnetometer& sensor, ReferenceCalibration calibration)
      : sensor_(sensor), calibration_(std::move(calibration)) {}
  [[nodiscard]] std::string name() const override;
  // One good sample in the cage frame; a saturated, stale or frozen one is retried, then refused
  // (hh::HardwareError): a reference must not pass off a bad reading.
  [[nodiscard]] Eigen::Vector3d sample_uT() override;

 private:
  sensors::Magnetometer& sensor_;
  ReferenceCalibration calibration_;
};

}  // namespace hh::runner
