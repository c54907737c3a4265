// Thrust allocation (book Sect. 1.3): from a demanded body wrench tau [N, N m] (6) to thruster
// commands u_bar [V] (n), for tau = T F_T u_bar.
#pragma once

#include <string>

#include "rovbench/model/dynamics.h"

namespace rovbench {

enum class AllocationMethod {
  PseudoInverse,  ///< Moore-Penrose pseudoinverse (Eq. 1.41), then clipping to the limits
  Weighted,       ///< weighted generalised inverse W^-1 T' (T W^-1 T')^-1 (Eq. 1.40), then clipping
  Constrained,    ///< min ||T F_T u - tau||^2 (+ a tiny regularisation) subject to the command limits;
                  ///< the pseudoinverse command where that is within the limits
};

const char* AllocationName(AllocationMethod m);
/// "pseudoinverse", "weighted", "constrained"; InputError otherwise.
AllocationMethod ParseAllocation(const std::string& name);

struct AllocationResult {
  VecX command_V;          ///< n commands, always within the vehicle's limits and finite
  Vec6 delivered;          ///< T F_T command_V [N, N m]
  Vec6 unmet;              ///< tau - delivered: the wrench the limits did not allow
  bool saturated = false;  ///< some command sits on a limit
};

/// Allocates wrenches for one vehicle; precomputes the inverses, so the inverse methods cost one
/// n x 6 product per call (Constrained adds a small box-constrained QP when a limit is hit). Keeps
/// a pointer to `model`, which must outlive it. Allocate keeps no state, so calls may run in
/// parallel on one Allocator.
class Allocator {
 public:
  /// `weights` (n, positive) for Weighted; ignored otherwise (empty means ones).
  Allocator(const Model& model, AllocationMethod method, const VecX& weights = VecX());
  /// The allocator keeps a pointer to the model: a temporary would dangle.
  Allocator(Model&&, AllocationMethod, const VecX& = VecX()) = delete;

  /// Throws RunError naming the entry if tau is not finite: a non-finite demand never reaches
  /// the thrusters.
  AllocationResult Allocate(const Vec6& tau) const;
  /// The same into `out`, reusing its command vector (no allocation once sized: the closed loop's
  /// per-sample form).
  void Allocate(const Vec6& tau, AllocationResult* out) const;

  AllocationMethod method() const { return method_; }
  const MatX& inverse() const { return inverse_; }  ///< n x 6 (pseudo- or weighted inverse of T F_T)

 private:
  const Model* model_;
  AllocationMethod method_;
  MatX inverse_;
};

}  // namespace rovbench
