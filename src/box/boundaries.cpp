#include "box/boundaries.hpp"

#include <stdexcept>

#include "box/kraynik_reinelt.hpp"

namespace rheodem {

std::optional<Boundaries> boundaries_from_name(const std::string& name) {
  if (name == "lees-edwards") return Boundaries::lees_edwards;
  if (name == "deforming") return Boundaries::deforming;
  if (name == "kraynik-reinelt") return Boundaries::kraynik_reinelt;
  if (name == "generalised-kraynik-reinelt") return Boundaries::generalised_kraynik_reinelt;
  return std::nullopt;
}

const char* boundaries_name(Boundaries b) {
  switch (b) {
    case Boundaries::lees_edwards: return "lees-edwards";
    case Boundaries::deforming: return "deforming";
    case Boundaries::kraynik_reinelt: return "kraynik-reinelt";
    case Boundaries::generalised_kraynik_reinelt: return "generalised-kraynik-reinelt";
  }
  return "?";
}

namespace {
KraynikReineltFamily family(Boundaries b) {
  return b == Boundaries::kraynik_reinelt ? KraynikReineltFamily::planar
                                          : KraynikReineltFamily::generalised;
}
}  // namespace

Boundaries resolve_boundaries(const std::string& name, bool simple_shear, const Mat3& g) {
  if (name == "auto") return simple_shear ? Boundaries::lees_edwards : Boundaries::deforming;
  const auto b = boundaries_from_name(name);
  if (!b) throw std::invalid_argument("unknown boundaries \"" + name + "\"");
  switch (*b) {
    case Boundaries::lees_edwards:
      if (!simple_shear) throw std::invalid_argument("Lees-Edwards boundaries are for flow.type = \"shear\" only");
      break;
    case Boundaries::deforming:
      if (simple_shear)
        throw std::invalid_argument(
            "simple shear uses Lees-Edwards boundaries (a deforming cell would bound its strain)");
      break;
    case Boundaries::kraynik_reinelt:
    case Boundaries::generalised_kraynik_reinelt:
      if (simple_shear) throw std::invalid_argument("Kraynik-Reinelt boundaries are for extensional flows");
      kraynik_reinelt_lattice(family(*b), g);  // throws when the flow does not fit
      break;
  }
  return *b;
}

bool unbounded(Boundaries b) { return b != Boundaries::deforming; }

std::unique_ptr<Deformation> make_deformation(Boundaries b, const Box& initial, const Mat3& g) {
  switch (b) {
    case Boundaries::lees_edwards: return std::make_unique<ShearDeformation>(initial);
    case Boundaries::deforming: return std::make_unique<AffineDeformation>(initial, g);
    case Boundaries::kraynik_reinelt:
    case Boundaries::generalised_kraynik_reinelt:
      return std::make_unique<KraynikReineltDeformation>(initial, g,
                                                         kraynik_reinelt_lattice(family(b), g).units);
  }
  throw std::logic_error("unknown boundaries");
}

std::optional<Mat3> required_cell_shape(Boundaries b, const Mat3& g) {
  if (b != Boundaries::kraynik_reinelt && b != Boundaries::generalised_kraynik_reinelt) return std::nullopt;
  return kraynik_reinelt_lattice(family(b), g).shape;
}

}  // namespace rheodem
