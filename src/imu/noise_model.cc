#include "imu/noise_model.h"

#include <cmath>

namespace panoair::imu {

double NoiseParams::GyroSampleSigma() const { return gyroscope_noise_density * std::sqrt(rate_hz); }
double NoiseParams::AccelSampleSigma() const {
  return accelerometer_noise_density * std::sqrt(rate_hz);
}
double NoiseParams::GyroBiasStepSigma() const { return gyroscope_random_walk / std::sqrt(rate_hz); }
double NoiseParams::AccelBiasStepSigma() const {
  return accelerometer_random_walk / std::sqrt(rate_hz);
}

}  // namespace panoair::imu
