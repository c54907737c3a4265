// CSV files of identification data (rovbench/identification/experiments.h: IdentificationData).
//
// Header: `t_s,u1_V,...,un_V,<channel>_<unit>,...`: the time in s, the n thruster commands in V
// (n >= 0, numbered from 1, in order), then one column per sensor channel named by the channel and
// its unit in the spelling of KnownUnits() (`w_m_s`, `r_rad_s`, `z_m`, `ax_m_s2`, ...). One row per
// sample, time strictly increasing, every value finite, printed with 17 significant digits so that
// a file reads back to the identical doubles. Blank lines are skipped; a CR before the LF is allowed.
#pragma once

#include <string>
#include <vector>

#include "rovbench/identification/experiments.h"

namespace rovbench {

/// Writes `data` to `path` atomically (a complete file or none). Throws InputError naming the file
/// when the record is invalid (ValidateIdentificationData) or the file cannot be written.
void WriteIdentificationCsv(const IdentificationData& data, const std::string& path);

struct IdentificationReadOptions {
  int thruster_count = -1;                    ///< required number of command columns; -1: any
  std::vector<std::string> required_columns;  ///< header names that must be present, e.g. "w_m_s"
};

/// Reads a file in the format above; data.source = path. Throws InputError naming the file and the
/// line (and, for a cell, the column number and name): an empty file, a header not starting with
/// t_s, command columns out of order, a column name without a known unit, duplicate columns,
/// missing required columns (all named), a row with more or fewer cells than the header, a cell that
/// is not a number or not finite, a time that does not increase, no data rows.
IdentificationData ReadIdentificationCsv(const std::string& path,
                                         const IdentificationReadOptions& options = {});

/// The header name of a channel: `<name>_<unit>`.
std::string IdentificationColumnName(const std::string& channel, const std::string& unit);

}  // namespace rovbench
