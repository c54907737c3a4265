#include "rovbench/analysis/book_linear.h"

#include "rovbench/analysis/linearize.h"

namespace rovbench {

// Sect. 4.1's model is the vertical-plane case of the general frozen model (linearize.h).
Mat6 BookCoriolisLinear(const Model& model, double u_o, double w_o) {
  return BookFrozenCoriolis(model, BookPlane::Vertical, {u_o, 0.0, w_o, 0.0, 0.0});
}

StateSpace BookVelocityModel(const Model& model, double u_o, double w_o) {
  return BookVelocityModel(model, BookPlane::Vertical, {u_o, 0.0, w_o, 0.0, 0.0});
}

}  // namespace rovbench
