// The reduced closed-chain model checked against independent computations: energy balance,
// brute-force kinetic energy of the four links, Lagrange's equations by finite differences, the
// constrained model with Lagrange multipliers (thesis eq. 2.43).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "fivebar/dynamics/dynamic_model.hpp"

namespace fivebar::dynamics {
namespace {

using kinematics::wrap_angle;
constexpr double kPi = std::numbers::pi;

/// f'(0) by the five-point central stencil, error O(h^4).
template <class F>
auto first_derivative(const F& f, double h) -> decltype(f(0.0)) {
  return (f(-2.0 * h) - 8.0 * f(-h) + 8.0 * f(h) - f(2.0 * h)) / (12.0 * h);
}

/// f''(0) by the five-point central stencil, error O(h^4).
template <class F>
auto second_derivative(const F& f, double h) -> decltype(f(0.0)) {
  return (-f(-2.0 * h) + 16.0 * f(-h) - 30.0 * f(0.0) + 16.0 * f(h) - f(2.0 * h)) / (12.0 * h * h);
}

/// DexTAR with every parameter moved off its symmetric value, so that each term of the model
/// (off-axis centres of mass, rotor inertia, unequal arms) carries weight.
model::RobotModel asymmetric_robot() {
  model::RobotModel robot = model::dextar();
  robot.name = "asymmetric";
  robot.geometry.proximal_3 = 0.210;
  robot.links[0].com_y = 0.012;
  robot.links[1].com_y = -0.020;
  robot.links[2].com_x = 0.070;
  robot.links[2].com_y = -0.015;
  robot.links[3].com_y = 0.025;
  robot.rotor_inertia = 2.5e-4;
  return robot;
}

std::vector<model::RobotModel> robots() {
  return {model::dextar(), model::rp5ah(), asymmetric_robot()};
}

/// Seeded random states where the model is defined and |sin(distal angle)| >= min_type2.
struct StateSampler {
  const DynamicModel& dynamics;
  std::mt19937_64 random;
  double min_type2;
  std::uniform_real_distribution<double> angle{-kPi, kPi};
  std::normal_distribution<double> normal{0.0, 1.0};

  StateSampler(const DynamicModel& model, unsigned seed, double min_type2_measure = 0.05)
      : dynamics(model), random(seed), min_type2(min_type2_measure) {}

  Joints configuration() {
    for (;;) {
      const Joints q(angle(random), angle(random));
      const auto measure = dynamics.kinematics().type2_measure(q);
      if (measure && std::abs(*measure) >= min_type2) return q;
    }
  }
  /// A random vector, typical magnitude `scale`.
  Vec2 vector(double scale) { return scale * Vec2(normal(random), normal(random)); }
};

/// Rigid-body kinetic energy of the four links and the rotors at (q, qd), from link poses only:
/// link frames built from O, A, C of FiveBar::pose, velocities by central differences along q + t
/// qd.
double brute_force_kinetic_energy(const DynamicModel& dynamics, const Joints& q, const Vec2& qd) {
  struct LinkPose {
    Vec2 com;
    double angle;
  };
  const auto& robot = dynamics.robot();
  const auto links_at = [&](double t) {
    const auto p = dynamics.kinematics().pose(q + t * qd);
    EXPECT_TRUE(p);
    const std::array<std::pair<Vec2, Vec2>, 4> segments{
        std::pair{p->base_1, p->elbow_1}, std::pair{p->elbow_1, p->tool},
        std::pair{p->base_2, p->elbow_2}, std::pair{p->elbow_2, p->tool}};
    std::array<LinkPose, 4> poses;
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec2 axis = segments[k].second - segments[k].first;
      const double theta = std::atan2(axis.y(), axis.x());
      const Vec2 local(robot.links[k].com_x, robot.links[k].com_y);
      poses[k] = {segments[k].first + Eigen::Rotation2Dd(theta) * local, theta};
    }
    return poses;
  };
  const double h = 1e-6;
  const auto ahead = links_at(h);
  const auto behind = links_at(-h);
  double energy = 0.5 * robot.rotor_inertia * qd.squaredNorm();
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec2 velocity = (ahead[k].com - behind[k].com) / (2.0 * h);
    const double rate = wrap_angle(ahead[k].angle - behind[k].angle) / (2.0 * h);
    energy += 0.5 * robot.links[k].mass * velocity.squaredNorm() +
              0.5 * robot.links[k].inertia_zz * rate * rate;
  }
  return energy;
}

TEST(DynamicModel, MassMatrixMatchesBruteForceKineticEnergyOfTheLinks) {
  for (const auto& robot : robots()) {
    const DynamicModel dynamics(robot);
    StateSampler sampler(dynamics, 11);
    for (int i = 0; i < 300; ++i) {
      const Joints q = sampler.configuration();
      const auto m = dynamics.mass_matrix(q);
      ASSERT_TRUE(m.ok()) << m.message();
      // Polarization: T(e1) = M11/2, T(e2) = M22/2, T(e1 + e2) = (M11 + 2 M12 + M22)/2.
      const double t1 = brute_force_kinetic_energy(dynamics, q, Vec2(1.0, 0.0));
      const double t2 = brute_force_kinetic_energy(dynamics, q, Vec2(0.0, 1.0));
      const double t12 = brute_force_kinetic_energy(dynamics, q, Vec2(1.0, 1.0));
      const double scale = m.value.norm();
      EXPECT_NEAR(m.value(0, 0), 2.0 * t1, 1e-6 * scale) << robot.name;
      EXPECT_NEAR(m.value(1, 1), 2.0 * t2, 1e-6 * scale) << robot.name;
      EXPECT_NEAR(m.value(0, 1), t12 - t1 - t2, 1e-6 * scale) << robot.name;
      const Vec2 qd = sampler.vector(5.0);
      const auto energy = dynamics.kinetic_energy(q, qd);
      ASSERT_TRUE(energy.ok());
      EXPECT_NEAR(energy.value, brute_force_kinetic_energy(dynamics, q, qd),
                  1e-6 * scale * qd.squaredNorm())
          << robot.name;
    }
  }
}

TEST(DynamicModel, MassMatrixIsSymmetricPositiveDefinite) {
  for (const auto& robot : robots()) {
    const DynamicModel dynamics(robot);
    StateSampler sampler(dynamics, 12, 1e-3);
    for (int i = 0; i < 5000; ++i) {
      const Joints q = sampler.configuration();
      const auto m = dynamics.mass_matrix(q);
      ASSERT_TRUE(m.ok()) << m.message();
      ASSERT_EQ(m.value(0, 1), m.value(1, 0));
      const Eigen::SelfAdjointEigenSolver<Mat2> eigen(m.value);
      ASSERT_GT(eigen.eigenvalues().minCoeff(), 0.0) << robot.name << " q = " << q.transpose();
    }
  }
}

TEST(DynamicModel, PowerEqualsRateOfKineticEnergyAlongSmoothMotions) {
  for (const auto& robot : robots()) {
    const DynamicModel dynamics(robot);
    StateSampler sampler(dynamics, 13);
    for (int i = 0; i < 500; ++i) {
      // q(t) = q0 + v t + a t^2/2 + j t^3/6, checked at t = 0.
      const Joints q0 = sampler.configuration();
      const Vec2 v = sampler.vector(10.0);
      const Vec2 a = sampler.vector(200.0);
      const Vec2 j = sampler.vector(5000.0);
      const auto energy_at = [&](double t) {
        const Joints q = q0 + v * t + a * (t * t / 2.0) + j * (t * t * t / 6.0);
        const Vec2 qd = v + a * t + j * (t * t / 2.0);
        const auto energy = dynamics.kinetic_energy(q, qd);
        EXPECT_TRUE(energy.ok());
        return energy.value;
      };
      const double energy_rate = first_derivative(energy_at, 1e-5);
      const auto tau = dynamics.inverse(q0, v, a);
      ASSERT_TRUE(tau.ok());
      const double power = tau.value.dot(v);
      EXPECT_NEAR(power, energy_rate, 1e-6 * (std::abs(power) + tau.value.norm() * v.norm()))
          << robot.name << " q = " << q0.transpose();
    }
  }
}

TEST(DynamicModel, CoriolisMatchesLagrangeEquationsOfTheReducedMassMatrix) {
  // c_i = sum_jk (dM_ij/dq_k - 0.5 dM_jk/dq_i) qd_j qd_k, with dM/dq by central differences.
  for (const auto& robot : robots()) {
    const DynamicModel dynamics(robot);
    StateSampler sampler(dynamics, 14);
    for (int n = 0; n < 500; ++n) {
      const Joints q = sampler.configuration();
      const Vec2 qd = sampler.vector(10.0);
      std::array<Mat2, 2> dm;
      const double h = 1e-6;
      for (int k = 0; k < 2; ++k) {
        const Joints step = h * Joints::Unit(k);
        dm[k] = (dynamics.mass_matrix(q + step).value - dynamics.mass_matrix(q - step).value) /
                (2.0 * h);
      }
      Vec2 expected = Vec2::Zero();
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
          for (int k = 0; k < 2; ++k) {
            expected[i] += (dm[k](i, j) - 0.5 * dm[i](j, k)) * qd[j] * qd[k];
          }
        }
      }
      const auto c = dynamics.coriolis(q, qd);
      ASSERT_TRUE(c.ok());
      const double scale = (dm[0].norm() + dm[1].norm()) * qd.squaredNorm();
      EXPECT_NEAR(c.value[0], expected[0], 1e-6 * scale) << robot.name;
      EXPECT_NEAR(c.value[1], expected[1], 1e-6 * scale) << robot.name;
    }
  }
}

TEST(ArmModel, CoriolisMatchesLagrangeEquationsOfTheArmMassMatrix) {
  const model::RobotModel robot = asymmetric_robot();
  std::mt19937_64 random(15);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::normal_distribution<double> rate(0.0, 10.0);
  for (int arm = 0; arm < 2; ++arm) {
    const ArmModel model(robot, arm);
    for (int n = 0; n < 1000; ++n) {
      const double qd_rel = angle(random);
      const Vec2 rates(rate(random), rate(random));
      // M depends on the relative distal angle only: F_i = dM_i./dq_d qdot_d . qdot - 0.5 delta_i1
      // qdot^T dM/dq_d qdot.
      const double h = 1e-6;
      const Mat2 dm = (model.mass_matrix(std::cos(qd_rel + h), std::sin(qd_rel + h)) -
                       model.mass_matrix(std::cos(qd_rel - h), std::sin(qd_rel - h))) /
                      (2.0 * h);
      Vec2 expected = dm * rates * rates[1];
      expected[1] -= 0.5 * rates.dot(dm * rates);
      const Vec2 f = model.coriolis(std::cos(qd_rel), std::sin(qd_rel), rates);
      EXPECT_NEAR(f[0], expected[0], 1e-7 * (1.0 + rates.squaredNorm()));
      EXPECT_NEAR(f[1], expected[1], 1e-7 * (1.0 + rates.squaredNorm()));
      const Mat2 m = model.mass_matrix(std::cos(qd_rel), std::sin(qd_rel));
      EXPECT_EQ(m(0, 1), m(1, 0));
    }
  }
}

TEST(DynamicModel, PassiveRatesMatchDifferencesOfTheKinematics) {
  for (const auto& robot : robots()) {
    const DynamicModel dynamics(robot);
    const kinematics::FiveBar& five_bar = dynamics.kinematics();
    StateSampler sampler(dynamics, 16);
    for (int n = 0; n < 1000; ++n) {
      const Joints q0 = sampler.configuration();
      const Vec2 v = sampler.vector(5.0);
      const Vec2 a = sampler.vector(100.0);
      const Vec2 origin(five_bar.passive(q0)->q2, five_bar.passive(q0)->q4);
      // Passive angles along q(t), unwrapped about their value at t = 0.
      const auto passive_at = [&](double t) {
        const auto p = five_bar.passive(q0 + v * t + a * (t * t / 2.0));
        EXPECT_TRUE(p);
        return Vec2(origin[0] + wrap_angle(p->q2 - origin[0]),
                    origin[1] + wrap_angle(p->q4 - origin[1]));
      };
      const Vec2 velocity = first_derivative(passive_at, 1e-5);
      const Vec2 acceleration = second_derivative(passive_at, 1e-5);

      const auto motion = dynamics.passive_motion(q0, v);
      ASSERT_TRUE(motion.ok());
      const double scale_v = 1.0 + motion.value.jacobian.norm() * v.norm();
      EXPECT_NEAR(motion.value.velocity[0], velocity[0], 1e-6 * scale_v);
      EXPECT_NEAR(motion.value.velocity[1], velocity[1], 1e-6 * scale_v);
      EXPECT_LT((motion.value.velocity - motion.value.jacobian * v).norm(), 1e-12 * scale_v);
      const Vec2 model_acceleration = motion.value.jacobian * a + motion.value.acceleration_bias;
      const double scale_a =
          1.0 + model_acceleration.norm() + motion.value.acceleration_bias.norm();
      EXPECT_NEAR(model_acceleration[0], acceleration[0], 2e-4 * scale_a) << robot.name;
      EXPECT_NEAR(model_acceleration[1], acceleration[1], 2e-4 * scale_a) << robot.name;
    }
  }
}

/// Closure residual g(q1, q2, q3, q4) = A1 + l2 e(q1 + q2) - A2 - l4 e(q3 + q4) (thesis eq. 2.22).
Vec2 closure_residual(const model::RobotModel& robot, const Eigen::Vector4d& qf) {
  const auto& g = robot.geometry;
  const auto unit = [](double angle) { return Vec2(std::cos(angle), std::sin(angle)); };
  return Vec2(-g.base_distance / 2.0, 0.0) + g.proximal_1 * unit(qf[0]) +
         g.distal_2 * unit(qf[0] + qf[1]) - Vec2(g.base_distance / 2.0, 0.0) -
         g.proximal_3 * unit(qf[2]) - g.distal_4 * unit(qf[2] + qf[3]);
}

/// The constraint Jacobian J_c = dg/dq (eq. 2.25) by central differences.
Eigen::Matrix<double, 2, 4> constraint_jacobian(const model::RobotModel& robot,
                                                const Eigen::Vector4d& qf) {
  Eigen::Matrix<double, 2, 4> jc;
  const double h = 1e-6;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector4d step = h * Eigen::Vector4d::Unit(k);
    jc.col(k) =
        (closure_residual(robot, qf + step) - closure_residual(robot, qf - step)) / (2.0 * h);
  }
  return jc;
}

TEST(DynamicModel, ForwardMatchesTheLagrangeMultiplierModel) {
  // Eq. 2.43: M_f qf_ddot + F + J_c^T lambda = B tau, J_c qf_ddot + J_c_dot qf_dot = 0, solved as
  // one 6x6 system in (qf_ddot, lambda), with J_c and J_c_dot by finite differences of the closure.
  for (const auto& robot : robots()) {
    const DynamicModel dynamics(robot);
    const ArmModel arm_1(robot, 0), arm_2(robot, 1);
    StateSampler sampler(dynamics, 22);
    for (int n = 0; n < 300; ++n) {
      const Joints q = sampler.configuration();
      const Vec2 qd = sampler.vector(10.0);
      const Vec2 tau = sampler.vector(5.0);
      const auto passive = dynamics.kinematics().passive(q);
      ASSERT_TRUE(passive);
      const Eigen::Vector4d qf(q[0], passive->q2, q[1], passive->q4);
      const Eigen::Matrix<double, 2, 4> jc = constraint_jacobian(robot, qf);
      // Passive rates from J_c qf_dot = 0.
      Mat2 jc_passive, jc_actuated;
      jc_passive << jc.col(1), jc.col(3);
      jc_actuated << jc.col(0), jc.col(2);
      const Vec2 passive_rates = -jc_passive.inverse() * (jc_actuated * qd);
      const Eigen::Vector4d qfd(qd[0], passive_rates[0], qd[1], passive_rates[1]);
      const double h = 1e-5;
      const Vec2 jc_dot_qfd =
          (constraint_jacobian(robot, qf + h * qfd) - constraint_jacobian(robot, qf - h * qfd)) *
          qfd / (2.0 * h);

      Eigen::Matrix<double, 6, 6> system = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
      system.block<2, 2>(0, 0) = arm_1.mass_matrix(std::cos(qf[1]), std::sin(qf[1]));
      system.block<2, 2>(2, 2) = arm_2.mass_matrix(std::cos(qf[3]), std::sin(qf[3]));
      system.block<4, 2>(0, 4) = jc.transpose();
      system.block<2, 4>(4, 0) = jc;
      rhs.segment<2>(0) = -arm_1.coriolis(std::cos(qf[1]), std::sin(qf[1]), qfd.segment<2>(0));
      rhs.segment<2>(2) = -arm_2.coriolis(std::cos(qf[3]), std::sin(qf[3]), qfd.segment<2>(2));
      rhs[0] += tau[0];
      rhs[2] += tau[1];
      rhs.segment<2>(4) = -jc_dot_qfd;
      const Eigen::Matrix<double, 6, 1> solution = system.fullPivLu().solve(rhs);

      const auto qdd = dynamics.forward(q, qd, tau);
      ASSERT_TRUE(qdd.ok());
      const double scale = 1.0 + qdd.value.norm() + qd.squaredNorm();
      EXPECT_NEAR(qdd.value[0], solution[0], 1e-5 * scale) << robot.name;
      EXPECT_NEAR(qdd.value[1], solution[2], 1e-5 * scale) << robot.name;
    }
  }
}

TEST(DynamicModel, ForwardInvertsInverse) {
  for (const auto& robot : robots()) {
    const DynamicModel dynamics(robot);
    StateSampler sampler(dynamics, 17);
    for (int n = 0; n < 5000; ++n) {
      const Joints q = sampler.configuration();
      const Vec2 qd = sampler.vector(20.0);
      const Vec2 qdd = sampler.vector(500.0);
      const auto tau = dynamics.inverse(q, qd, qdd);
      ASSERT_TRUE(tau.ok());
      const auto back = dynamics.forward(q, qd, tau.value);
      ASSERT_TRUE(back.ok());
      EXPECT_LT((back.value - qdd).norm(), 1e-8 * (1.0 + qdd.norm() + qd.squaredNorm()))
          << robot.name << " q = " << q.transpose();
    }
  }
}

TEST(DynamicModel, CoriolisIsZeroAtRestAndQuadraticInVelocity) {
  for (const auto& robot : robots()) {
    const DynamicModel dynamics(robot);
    StateSampler sampler(dynamics, 18, 1e-3);
    for (int n = 0; n < 2000; ++n) {
      const Joints q = sampler.configuration();
      const Vec2 qd = sampler.vector(10.0);
      const auto at_rest = dynamics.coriolis(q, Vec2::Zero());
      ASSERT_TRUE(at_rest.ok());
      EXPECT_EQ(at_rest.value, Vec2::Zero());
      const Vec2 c = dynamics.coriolis(q, qd).value;
      const Vec2 c_double = dynamics.coriolis(q, 2.0 * qd).value;
      const Vec2 c_reversed = dynamics.coriolis(q, -qd).value;
      EXPECT_LT((c_double - 4.0 * c).norm(), 1e-12 * c_double.norm() + 1e-300);
      EXPECT_LT((c_reversed - c).norm(), 1e-12 * c.norm() + 1e-300);
    }
  }
}

TEST(DynamicModel, RotorInertiaAddsExactlyToTheDiagonal) {
  model::RobotModel without = asymmetric_robot();
  without.rotor_inertia = 0.0;
  model::RobotModel with = without;
  with.rotor_inertia = 3.7e-4;
  const DynamicModel bare(without), geared(with);
  StateSampler sampler(bare, 19);
  for (int n = 0; n < 1000; ++n) {
    const Joints q = sampler.configuration();
    const Vec2 qd = sampler.vector(10.0);
    const Mat2 difference = geared.mass_matrix(q).value - bare.mass_matrix(q).value;
    const double scale = 1e-14 * bare.mass_matrix(q).value.norm();
    EXPECT_NEAR(difference(0, 0), with.rotor_inertia, scale);
    EXPECT_NEAR(difference(1, 1), with.rotor_inertia, scale);
    EXPECT_NEAR(difference(0, 1), 0.0, scale);
    EXPECT_NEAR(difference(1, 0), 0.0, scale);
    const Vec2 c_difference = geared.coriolis(q, qd).value - bare.coriolis(q, qd).value;
    EXPECT_LT(c_difference.norm(), 1e-12 * bare.coriolis(q, qd).value.norm() + 1e-300);
  }
}

TEST(DynamicModel, NormalizedTermsGiveTheTorqueOfTheTimeScaledPath) {
  const DynamicModel dynamics(asymmetric_robot());
  StateSampler sampler(dynamics, 20);
  std::uniform_real_distribution<double> duration(0.05, 2.0);
  const Vec2 tau_max(20.0, 15.0);
  for (int n = 0; n < 1000; ++n) {
    const Joints q = sampler.configuration();
    const Vec2 dq_ds = sampler.vector(2.0);
    const Vec2 d2q_ds2 = sampler.vector(10.0);
    const double t_total = duration(sampler.random);
    const auto normalized = dynamics.normalized(q, dq_ds, d2q_ds2, tau_max);
    ASSERT_TRUE(normalized.ok());
    const auto& n_terms = normalized.value;
    const auto tau = dynamics.inverse(q, dq_ds / t_total, d2q_ds2 / (t_total * t_total));
    ASSERT_TRUE(tau.ok());
    // psi = tau / tau_max = H / T^2 + Gbar (eq. 6.8, 6.11), Gbar = 0 for a horizontal robot.
    const Vec2 psi = tau.value.cwiseQuotient(tau_max);
    const Vec2 expected = n_terms.path_torque / (t_total * t_total) + n_terms.gravity;
    EXPECT_LT((psi - expected).norm(), 1e-12 * (1.0 + psi.norm()));
    EXPECT_EQ(n_terms.gravity, Vec2::Zero());
    EXPECT_LT((n_terms.mass * d2q_ds2 + n_terms.coriolis - n_terms.path_torque).norm(),
              1e-14 * (1.0 + n_terms.path_torque.norm()));
    const Mat2 m = dynamics.mass_matrix(q).value;
    EXPECT_NEAR(n_terms.mass(1, 0), m(1, 0) / tau_max[1], 1e-15);
  }
  EXPECT_EQ(
      dynamics.normalized(sampler.configuration(), Vec2::Ones(), Vec2::Ones(), Vec2(20.0, 0.0))
          .status,
      Status::InvalidInput);
}

TEST(DynamicModel, PathTorquesEqualTheGeneralTermsOnSeededRandomStates) {
  for (const model::RobotModel& robot : robots()) {
    SCOPED_TRACE(robot.name);
    const DynamicModel dynamics(robot);
    StateSampler sampler(dynamics, 27, 0.01);
    for (int n = 0; n < 3000; ++n) {
      const Joints q = sampler.configuration();
      const Vec2 dq_ds = sampler.vector(2.0);
      const Vec2 d2q_ds2 = sampler.vector(10.0);
      const auto torques = dynamics.path_torques(q, dq_ds, d2q_ds2);
      const auto terms = dynamics.terms(q, dq_ds);
      ASSERT_TRUE(torques.ok() && terms.ok());
      // tau = a sdd + b sd^2 with q_dot = q' sd, q_ddot = q' sdd + q'' sd^2.
      const Vec2 a = terms.value.mass * dq_ds;
      const Vec2 b = terms.value.mass * d2q_ds2 + terms.value.coriolis;
      EXPECT_LT((torques.value.a - a).norm(), 1e-12 * (1.0 + a.norm()));
      EXPECT_LT((torques.value.b - b).norm(), 1e-12 * (1.0 + b.norm()));
    }
  }
}

/// q1, q3 that put A1, C, A2 nearly on one line (distal angle near pi) for DexTAR:
/// A_i = (-/+ (l2 - shortfall), y).
Joints aligned_configuration(const model::RobotModel& robot, double shortfall) {
  const auto& g = robot.geometry;
  const double dx = g.distal_2 - shortfall - g.base_distance / 2.0;
  const double y = std::sqrt(g.proximal_1 * g.proximal_1 - dx * dx);
  return {std::atan2(y, -dx), std::atan2(y, dx)};
}

TEST(DynamicModel, SingularAndDisassembledConfigurationsReturnStatus) {
  const DynamicModel dynamics(model::dextar());
  const Vec2 one = Vec2::Ones();
  const auto expect_everywhere = [&](const Joints& q, const Vec2& qd, Status status) {
    EXPECT_EQ(dynamics.mass_matrix(q).status, status);
    EXPECT_EQ(dynamics.coriolis(q, qd).status, status);
    EXPECT_EQ(dynamics.terms(q, qd).status, status);
    EXPECT_EQ(dynamics.inverse(q, qd, one).status, status);
    EXPECT_EQ(dynamics.forward(q, qd, one).status, status);
    EXPECT_EQ(dynamics.kinetic_energy(q, qd).status, status);
    EXPECT_EQ(dynamics.passive_motion(q, qd).status, status);
    EXPECT_EQ(dynamics.normalized(q, qd, one, one).status, status);
    EXPECT_EQ(dynamics.path_torques(q, qd, one).status, status);
  };
  expect_everywhere(Joints(kPi, 0.0), one, Status::Disassembled);

  // A hair short of aligned (exactly aligned may round to disassembled): sin(alpha) ~ 4e-7.
  const Joints aligned = aligned_configuration(dynamics.robot(), 5e-15);
  ASSERT_TRUE(dynamics.kinematics().pose(aligned));
  ASSERT_LT(std::abs(*dynamics.kinematics().type2_measure(aligned)), 1e-6);
  expect_everywhere(aligned, one, Status::Type2Singular);
  const DynamicModel tolerant(model::dextar(), 1e-3);
  const Joints close = aligned_configuration(dynamics.robot(), 1e-9);
  EXPECT_EQ(tolerant.inverse(close, one, one).status, Status::Type2Singular);
  EXPECT_TRUE(dynamics.inverse(close, one, one).ok());
  // Near the singularity the model is defined and grows without bound.
  StateSampler sampler(dynamics, 21);
  const auto m_close = dynamics.mass_matrix(close);
  ASSERT_TRUE(m_close.ok());
  EXPECT_GT(m_close.value.norm(),
            100.0 * dynamics.mass_matrix(sampler.configuration()).value.norm());

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Joints good = sampler.configuration();
  expect_everywhere(Joints(nan, 0.0), one, Status::InvalidInput);
  EXPECT_EQ(dynamics.coriolis(good, Vec2(0.0, nan)).status, Status::InvalidInput);
  EXPECT_EQ(dynamics.kinetic_energy(good, Vec2(0.0, nan)).status, Status::InvalidInput);
  EXPECT_EQ(dynamics.passive_motion(good, Vec2(nan, 0.0)).status, Status::InvalidInput);
  EXPECT_EQ(dynamics.normalized(good, one, Vec2(nan, 0.0), one).status, Status::InvalidInput);
  EXPECT_EQ(dynamics.inverse(good, one, Vec2(nan, 0.0)).status, Status::InvalidInput);
  EXPECT_EQ(dynamics.path_torques(good, Vec2(nan, 0.0), one).status, Status::InvalidInput);
  EXPECT_EQ(dynamics.path_torques(good, one, Vec2(nan, 0.0)).status, Status::InvalidInput);
  EXPECT_EQ(dynamics.forward(good, one, Vec2(0.0, INFINITY)).status, Status::InvalidInput);
  EXPECT_TRUE(dynamics.inverse(good, one, one).ok());
  for (const Status status : {Status::Ok, Status::InvalidInput, Status::Disassembled,
                              Status::Type2Singular, Status::SingularMass}) {
    EXPECT_FALSE(to_string(status).empty());
  }
}

TEST(DynamicModel, ConstructionRejectsBadRobotAndTolerance) {
  model::RobotModel broken = model::dextar();
  broken.links[3].mass = -1.0;
  EXPECT_THROW(DynamicModel{broken}, model::ModelError);
  EXPECT_THROW(DynamicModel(model::dextar(), -1e-3), model::ModelError);
  EXPECT_THROW(DynamicModel(model::dextar(), std::numeric_limits<double>::quiet_NaN()),
               model::ModelError);
  EXPECT_NO_THROW(DynamicModel(model::dextar(), 0.0));
}

}  // namespace
}  // namespace fivebar::dynamics
