// Kraynik-Reinelt cells: periodic boundaries for extensional flow at unbounded strain.
//
// A lattice L = H Z^3 deformed by a diagonal flow, H(s) = exp(diag(e) s) H(0), maps onto
// itself whenever exp(diag(e) s) = H M H^-1 for an integer matrix M of determinant 1
// (a lattice automorphism). If the lattice vectors are built from the eigenvectors of a
// symmetric integer matrix M (H(0) = V^T, rows the orthonormal eigenvectors, so
// diag(lambda) H(0) = H(0) M), stretching each flow axis by the eigenvalue assigned to
// it returns the lattice to itself: the cell can be remapped onto the original one.
//
// Planar extension (Kraynik & Reinelt, Int. J. Multiphase Flow 18, 1045, 1992):
// M = [[2, 1], [1, 1]] in the plane of the flow, eigenvalues lambda = (3 + sqrt5)/2 and
// 1/lambda. The lattice vectors lie at atan((sqrt5 - 1)/2) = 31.7175 deg to the
// stretching axis and the lattice returns to itself after every Hencky strain
// ln lambda = 0.962424 (one unit log vector l = ln(lambda) (e_stretch - e_compress)).
//
// Any diagonal traceless flow, uniaxial and biaxial included (the generalised method of
// Dobson, J. Chem. Phys. 141, 184103, 2014 and Hunt, Mol. Simul. 42, 347, 2016): the
// traceless diagonal strains form a plane, so two commuting automorphisms with
// independent log-eigenvalue vectors l1, l2 are needed. Here M1 = [[1,1,1],[1,2,2],[1,2,3]]
// (characteristic polynomial x^3 - 6x^2 + 5x - 1, the cubic field of discriminant 49,
// whose unit regulator is the smallest of all totally real cubic fields) and
// M2 = 3 I - 5 M1 + M1^2 (a polynomial in M1, so it commutes with it and shares its
// eigenvectors). Their log-eigenvalue vectors have equal length 2.050 at 60 degrees:
// the most compact lattice of totally positive units of that field, found by a search
// over a I + b M1 + c M1^2. H(0) is a rotated cube.
//
// The cell at Hencky strain s (one algorithm for both families):
//   1. log strain d = e s; write d = sum_k alpha_k l_k (least squares; exact for a
//      direction in the span of the units, checked at construction);
//   2. remove the integer parts: n_k = floor(alpha_k), r = d - sum_k n_k l_k; the cell
//      exp(diag r) H(0) spans the same lattice as exp(diag d) H(0) (each unit step is an
//      automorphism), with bounded entries however large s is: nothing is accumulated
//      and no cancellation between huge numbers occurs;
//   3. reduce that basis to its most compact equivalent (lattice_reduction.hpp), which
//      keeps the thinnest plane width above 0.78 (generalised) or 0.86 (planar, 0.45
//      without the reduction) of the starting cube's side at every strain.
// The epoch (the basis in use) is (n_1, n_2, U); any change is a remap of the cell.
//
// A continued run may start from any cell exp(diag d) H(0) U of such a lattice: the
// same units are automorphisms of it (diagonal matrices commute), which the
// constructor verifies (H^-1 exp(diag l_k) H integer).
#pragma once

#include <vector>

#include "box/deformation.hpp"

namespace rheodem {

enum class KraynikReineltFamily { planar, generalised };

// The units (log-eigenvalue vectors, one per flow axis) and the unit-volume starting
// cell of a family. Planar needs the flow's stretching, compressing and neutral axes.
struct KraynikReineltLattice {
  Mat3 shape;                // starting cell of unit volume
  std::vector<Vec3> units;   // log-eigenvalue vectors of the automorphisms
};
KraynikReineltLattice planar_kraynik_reinelt(int stretch_axis, int compress_axis);
KraynikReineltLattice generalised_kraynik_reinelt();

// The family's lattice for a diagonal traceless gradient per unit rate (throws
// std::invalid_argument naming the problem if the gradient is not one the family
// supports: planar needs diag(-c, c, 0) up to the order of the axes).
KraynikReineltLattice kraynik_reinelt_lattice(KraynikReineltFamily family, const Mat3& gradient_per_rate);

class KraynikReineltDeformation final : public Deformation {
 public:
  // `initial` must be a lattice the units map onto itself; `gradient_per_rate` diagonal,
  // in the span of the units.
  KraynikReineltDeformation(const Box& initial, const Mat3& gradient_per_rate,
                            std::vector<Vec3> units);
  CellState cell_at(double strain) const override;

 private:
  Mat3 initial_;
  Vec3 e_;                  // diagonal of the gradient per unit rate
  std::vector<Vec3> units_;
  double gram_[2][2] = {};  // inverse Gram matrix of the units (least squares)
};

}  // namespace rheodem
