// Drag tables (CSV): the CFD results the book fits its drag laws to (Sect. 3.6.2, Figs. 3.9-3.10,
// Tables 3.4-3.5), as `rovbench identify drag` reads them (docs/file-formats.md, "Drag tables").
//
// Header `speed_m_s,force_N` (a translation: speed [m/s], force [N]) or `speed_rad_s,moment_N_m` (a
// rotation: rate [rad/s], moment [N m]), then one `speed,force` row per point. Lines whose first
// non-blank character is '#' and blank lines are skipped anywhere; cells may have spaces around
// them; speeds may be negative (the laws are odd). Every value must be a finite number.
#pragma once

#include <string>

#include "rovbench/model/types.h"

namespace rovbench {

struct DragTable {
  VecX speed;             ///< [m/s] or [rad/s] (N >= 1)
  VecX force;             ///< [N] or [N m] (N)
  bool rotation = false;  ///< true for the speed_rad_s,moment_N_m header
};

/// Reads the table at `path`. InputError naming the file and, for a bad line, its 1-based number in
/// the file (comments and blank lines counted): an unreadable file, an empty one, a first line that
/// is not one of the two headers, a row without exactly 2 cells, a cell that is not a finite number
/// (with its column, 1 or 2), no rows after the header.
DragTable ReadDragTable(const std::string& path);

}  // namespace rovbench
