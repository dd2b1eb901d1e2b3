// Options that select the contact laws.
#pragma once

namespace hxdem {

// How the normal force behaves just before separation.
//  kAttractiveTail: the damped normal force may turn slightly attractive as the
//    spheres separate (the spring-dashpot result). The coefficient of
//    restitution then equals the input e exactly for Hertz-Mindlin damping.
//  kClipped: F_n >= 0 (no attraction). Contact ends earlier, so the measured
//    restitution is larger than the input: e_in 0.5 gives about 0.55.
enum class RestitutionMode { kAttractiveTail, kClipped };

// Rolling resistance (equations and sources: engine/src/rolling_friction.h).
//  kConstantTorque (a bare Simulation's default; a study's, StudyConfig and
//    the case library, is kCdt): the paper's eq. (6), EDEM "standard"/type A: on
//    each sphere tau = -mu_r |F_n| r_c w/|w|, with r_c its centre-to-contact
//    distance and w its own angular velocity, with a stick limit: when the
//    torque that brings the half-step spin (the one the contacts see) to zero
//    within one step is smaller than the sum of the contacts' mu_r |F_n| r_c,
//    that torque is applied instead, so a sphere at rest neither chatters nor
//    creeps.
//  kConstantTorqueLiteral: the same torque with no stick limit (EDEM type A
//    as written): a sphere at rest chatters, its spin flipping every step.
//  kCdt: LIGGGHTS's "cdt": per contact, mu_r (elastic F_n) R* along the
//    pair's RELATIVE angular velocity w_i - w_j (torsion part removed), equal
//    and opposite on the two spheres; no stick. The case library's default:
//    unlike the own-spin torque it does not brake spheres that roll together
//    with their neighbours (a rigidly rotating cluster has no relative spin),
//    and it is LIGGGHTS's law (docs/validation.md sections 2-3).
//  kEpsd: elastic-plastic spring-dashpot (Ai et al. 2011, EDEM type C):
//    an incremental rolling spring k_r = 2.25 k_n mu_r^2 R*^2 on the relative
//    rolling rotation, capped at mu_r R* |F_n|, with viscous damping. It holds
//    beds at rest without the chatter of the constant torque.
//  kNone: no rolling resistance.
enum class RollingModel { kConstantTorque, kConstantTorqueLiteral, kCdt, kEpsd, kNone };

struct ContactOptions {
  friend bool operator==(const ContactOptions&, const ContactOptions&) = default;
  RestitutionMode restitution_mode = RestitutionMode::kAttractiveTail;
  RollingModel rolling_model = RollingModel::kConstantTorque;
  double epsd_damping_ratio = 0.3;  // eta_r / eta_r,crit for kEpsd [-]
};

}  // namespace hxdem
