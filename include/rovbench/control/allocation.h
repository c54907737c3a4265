// Thrust allocation (book Sect. 1.3): from a demanded body wrench tau [N, N m] (6) to thruster
// commands u_bar [V] (n), for tau = T F_T u_bar.
#pragma once

#include <string>
#include <vector>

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
  VecX command_V;  ///< n commands, always within the vehicle's limits and finite
  Vec6 delivered;  ///< T F_T command_V (plus any stuck thrusters' wrench) [N, N m]
  Vec6 unmet;      ///< tau - delivered: what the limits or the faults did not allow
  /// What no command within the thrusters still working could give: the residual of the
  /// unconstrained (priority-weighted) allocation, nonzero only when a fault-aware allocator's
  /// configuration has lost rank. unmet - unreachable is what the limits withheld.
  Vec6 unreachable = Vec6::Zero();
  bool saturated = false;  ///< some command sits on a limit
};

/// What the allocator knows of the thrusters' health (a fault-aware allocator, docs/thrusters.md):
/// thruster i delivers effectiveness(i) times its nominal thrust (1 healthy, 0 lost, f degraded);
/// a stuck one has effectiveness 0 and fixed_thrust_N(i) [N] that it gives whatever it is told.
struct ThrusterHealth {
  VecX effectiveness;   ///< n, in [0, 1]
  VecX fixed_thrust_N;  ///< n, nonzero only for stuck thrusters [N]
  static ThrusterHealth Healthy(int n) { return {VecX::Ones(n), VecX::Zero(n)}; }
};

/// The wrench space the working thrusters span: rank of the effective configuration matrix
/// T F_T diag(effectiveness) (6 x n) and the degrees of freedom whose pure wrench is out of reach.
struct AllocationCapability {
  int rank = 6;
  std::vector<int> lost_dofs;    ///< 0..5 (surge .. yaw): e_j not in the range (residual > 1e-9)
  MatX uncontrollable;           ///< 6 x (6 - rank): orthonormal basis of the unreachable wrenches
  std::string Describe() const;  ///< e.g. "rank 5; pure surge, sway, yaw out of reach; lost direction ..."
};

/// Allocates wrenches for one vehicle; precomputes the inverses, so the inverse methods cost one
/// n x 6 product per call (Constrained adds a small box-constrained QP when a limit is hit). Keeps
/// a pointer to `model`, which must outlive it. Allocate keeps no state, so calls may run in
/// parallel on one Allocator.
class Allocator {
 public:
  /// `weights` (n, positive) for Weighted; ignored otherwise (empty means ones).
  Allocator(const Model& model, AllocationMethod method, const VecX& weights = VecX());
  /// A fault-aware allocator: it allocates over the thrusters `health` says still work (lost and
  /// stuck ones are commanded 0 V; a stuck one's wrench is subtracted from the demand first;
  /// degraded ones have their columns scaled), with the same method and limits. When the
  /// remaining thrusters cannot give every wrench, the residual is weighted by `priorities` (6,
  /// positive, [X Y Z K M N]): min ||diag(priorities) (T F_T u - tau)||, so that a degree of freedom
  /// of low priority gives way first (docs/thrusters.md; the default lets yaw give way).
  Allocator(const Model& model, AllocationMethod method, const VecX& weights, const ThrusterHealth& health,
            const Vec6& priorities = DefaultFaultPriorities());
  /// [1 1 1 1 1 0.01]: position, depth, roll and pitch before heading.
  static Vec6 DefaultFaultPriorities() { return (Vec6() << 1, 1, 1, 1, 1, 0.01).finished(); }
  /// The allocator keeps a pointer to the model: a temporary would dangle.
  Allocator(Model&&, AllocationMethod, const VecX& = VecX()) = delete;

  /// Throws RunError naming the entry if tau is not finite: a non-finite demand never reaches
  /// the thrusters.
  AllocationResult Allocate(const Vec6& tau) const;
  /// The same into `out`, reusing its command vector (no allocation once sized: the closed loop's
  /// per-sample form).
  void Allocate(const Vec6& tau, AllocationResult* out) const;

  AllocationMethod method() const { return method_; }
  const Model& model() const { return *model_; }
  /// Built with a ThrusterHealth (the fault-aware constructor), even an all-healthy one.
  bool fault_aware() const { return aware_; }
  const MatX& inverse() const { return inverse_; }  ///< n x 6 (pseudo- or weighted inverse of T F_T)
  const AllocationCapability& capability() const { return capability_; }
  const VecX& weights() const { return weights_; }  ///< as given (empty means ones)

 private:
  void Build(const VecX& weights);

  const Model* model_;
  AllocationMethod method_;
  MatX inverse_;
  VecX weights_;
  Mat6X map_;                  // T F_T diag(effectiveness)
  Vec6 fixed_ = Vec6::Zero();  // wrench of stuck thrusters
  bool has_fixed_ = false;
  std::vector<char> disabled_;  // thrusters a fault-aware allocator commands 0 V
  bool has_disabled_ = false;
  VecX lo_, hi_;                  // limits; [0, 0] for thrusters that cannot act
  MatX unreachable_;              // tau -> the residual no command gives (I - A (S A)^+ S), when rank < 6
  Vec6 priority_ = Vec6::Ones();  // S: residual weights (fault-aware only)
  bool prioritised_ = false;
  bool aware_ = false;
  AllocationCapability capability_;
};

/// The capability of any 6 x n configuration (rank by SVD with tolerance 1e-9 of the largest
/// singular value).
AllocationCapability ConfigurationCapability(const Mat6X& map);

}  // namespace rovbench
