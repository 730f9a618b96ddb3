// <imu name="imu" link="base" pos="0.1 0 0" rpy="0 0 0" gyro_rate="100" accel_rate="50"
//      gyro_arw="1e-4" gyro_bias_instability="1e-5" gyro_bias_time="100" gyro_rrw="1e-7"
//      gyro_bias="0 0 0" accel_noise="1e-3" accel_bias="0 0 0" accel_bias_walk="0"/>:
// an inertial measurement unit on a link: a three-axis rate gyro and a three-axis
// accelerometer in the sensor frame S (pos, quat/rpy in the link frame), each sampled at
// its own rate and held in between, each with its own seeded random stream
// (stream_seed(scene seed, "imu.<body>.<name>.gyro" / ".accel")).
//
// Gyro, sample k every Tg = 1 / gyro_rate [s] (IEEE Std 952 terms):
//   w_meas = w_S + bias + b_k + r_k + n_k
//   n_k  ~ N(0, N^2 / Tg)              angle random walk N = gyro_arw [rad/s^(1/2)]:
//                                      Allan variance N^2 / tau
//   b_k  first-order Gauss-Markov, correlation time Tc = gyro_bias_time [s], stationary
//        standard deviation s = gyro_bias_instability / 0.6174 (b_{k+1} = e^(-Tg/Tc) b_k +
//        s sqrt(1 - e^(-2 Tg/Tc)) w): Allan variance
//        2 s^2 Tc / tau (1 - Tc / (2 tau) (3 - 4 e^(-tau/Tc) + e^(-2 tau/Tc))),
//        whose square root peaks at tau = 1.89 Tc at gyro_bias_instability [rad/s]
//        (the datasheet's bias instability is read off that minimum of the Allan deviation)
//   r_k  rate random walk K = gyro_rrw [rad/s^(3/2)]: r_{k+1} = r_k + K sqrt(Tg) w,
//        Allan variance K^2 tau / 3
//   bias a constant turn-on bias [rad/s]
// (each per axis, independent). w_S is the link's angular velocity in S axes at the
// sample time.
// Accelerometer, sample j every Ta = 1 / accel_rate [s]: the specific force at the sensor
// point averaged over the sample interval (the delta-velocity an IMU integrates):
//   f_meas = R_S^T ((v(t_j) - v(t_j - Ta)) / Ta - g) + bias + c_j + m_j
//   m_j  ~ N(0, VRW^2 / Ta)            velocity random walk VRW = accel_noise [m/s^(3/2)]
//   c_j  bias random walk: c_{j+1} = c_j + accel_bias_walk sqrt(Ta) w [m/s^(5/2)]
// v the velocity of the sensor point [m/s] (world), g gravity. Before its first sample
// each reads zero (the accelerometer's first sample comes after one interval).
// Channels: <body>.<name>.gyro.x .y .z [rad/s], .accel.x .y .z [m/s^2] (S axes). Truth:
// "imu.<name>.w" and "sensor.<name>.w" (the measured rate [rad/s], S axes: a controller's
// rate_sensor may name the IMU when S is the base's axes), "imu.<name>.f" (the measured
// specific force [m/s^2]).
#pragma once

#include <memory>

#include "engine/physics/effector.h"
#include "engine/spec/spec.h"

namespace tvsim {

std::unique_ptr<Effector> make_imu(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant);

// Allan deviation of the bias instability's Gauss-Markov process at its peak, over its
// stationary standard deviation: max over tau of sqrt(AVAR(tau)) / s (at tau = 1.89 Tc).
constexpr double kGaussMarkovAdevPeak = 0.6174;

}  // namespace tvsim
