// The choice of periodic boundaries, i.e. which deformation law moves the cell:
//   lees-edwards                 simple shear, tilted cell remapped (unbounded strain);
//   deforming                    any flow, the cell deforms affinely without remapping
//                                (the paper's extensional boxes: the strain is bounded
//                                by the contracting lengths);
//   kraynik-reinelt              planar extension, unbounded (kraynik_reinelt.hpp);
//   generalised-kraynik-reinelt  any diagonal traceless flow (planar, uniaxial, biaxial),
//                                unbounded.
// "auto" is lees-edwards for simple shear and deforming otherwise (the paper's set-up).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "box/deformation.hpp"

namespace rheodem {

enum class Boundaries { lees_edwards, deforming, kraynik_reinelt, generalised_kraynik_reinelt };

std::optional<Boundaries> boundaries_from_name(const std::string& name);
const char* boundaries_name(Boundaries b);

// Resolves a configured name ("auto" or one of the above) for a flow; throws
// std::invalid_argument saying why the pair does not fit.
Boundaries resolve_boundaries(const std::string& name, bool simple_shear, const Mat3& gradient_per_rate);

// True for the laws that never thin the cell without bound.
bool unbounded(Boundaries b);

// The deformation law, starting from `initial` (Kraynik-Reinelt laws check that it is
// one of their lattices).
std::unique_ptr<Deformation> make_deformation(Boundaries b, const Box& initial, const Mat3& gradient_per_rate);

// The unit-volume starting cell the Kraynik-Reinelt laws need (a rotated cube or square
// prism); nullopt for the others, whose starting cell is free.
std::optional<Mat3> required_cell_shape(Boundaries b, const Mat3& gradient_per_rate);

}  // namespace rheodem
