// Every physical constant and every default taken from the paper lives here
// (Cheal & Ness, extensional rheology of dense suspensions; ../shared/MODEL.md).
// Units: length = the small radius a is 0.5, mass from density rho = 1.
#pragma once

namespace rheodem {

inline constexpr double kPi = 3.14159265358979323846;

namespace paper {
inline constexpr double kSmallRadius = 0.5;         // a [length]
inline constexpr double kRadiusRatio = 1.4;         // large radius / a
inline constexpr double kDensity = 1.0;             // rho [mass/length^3]
inline constexpr double kFluidViscosity = 0.1;      // eta_f [mass/(time length)]
inline constexpr double kShearRate = 0.001;         // g [1/time]
inline constexpr double kNormalStiffness = 50000.0; // k_n [mass/time^2]
inline constexpr double kTangentialRatio = 2.0 / 7.0;  // k_t / k_n
inline constexpr double kFriction = 1.0;            // mu (paper: 0 and 1)
inline constexpr double kLubricationCutoff = 0.05;  // h_cut / a
inline constexpr double kLubricationMinGap = 0.001; // h_min / a
inline constexpr int kShearParticles = 12000;       // N under shear
inline constexpr double kWindowStart = 1.0;         // steady averaging window (strain)
inline constexpr double kWindowEnd = 4.5;
}  // namespace paper

// Einstein's coefficient: each isolated sphere adds (20 pi / 3) eta_f a^3 E to the
// stresslet, i.e. 5/2 phi to the relative viscosity.
inline constexpr double kEinsteinStressletFactor = 20.0 * kPi / 3.0;

}  // namespace rheodem
