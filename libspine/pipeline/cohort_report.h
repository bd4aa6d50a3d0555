#pragma once
// The cohort report of a batch (docs/batch.md): mean ± SD over patients of
// the numbers each patient's chain produced, in the layout of the papers'
// tables (Petit 2004 Table 3 for the stiffness factors; the 2023 paper's
// Tables 2-3 for the vertebral errors against the reconstructions, per
// vertebra and "All"). Written as DIR/cohort.md and DIR/cohort.csv.

#include <string>
#include <vector>

#include "core/output_policy.h"
#include "pipeline/batch_runner.h"

namespace spine {

/// Mean and sample SD (n - 1; 0 for one value) of the values of n patients.
struct CohortCell {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;
  bool is_count = false;  ///< a number of patients (mean = the count)
};

struct CohortTableRow {
  std::string name;
  std::vector<CohortCell> cells;  ///< one per column
};

struct CohortTable {
  std::string id;     ///< e.g. "ik_left" (cohort.csv's table column)
  std::string title;  ///< e.g. "Marker IK at the left bending film"
  std::vector<std::string> columns;
  std::vector<CohortTableRow> rows;
};

/// The tables over the patients of `summary` whose status is done or
/// skipped (unchanged since a successful run); a table none of them has a
/// number for is left out.
std::vector<CohortTable> MakeCohortTables(const BatchSummary& summary);

std::string CohortTablesToMarkdown(const BatchSummary& summary,
                                   const std::vector<CohortTable>& tables);
/// Long form: table,row,column,n,mean,sd (numbers in the units the column
/// names; counts with sd empty).
std::string CohortTablesToCsv(const std::vector<CohortTable>& tables);

/// The report's files in `out_dir`, for the output checks.
std::vector<std::string> CohortReportFiles(const std::string& out_dir);

/// Writes OUT/cohort.md and OUT/cohort.csv, each whole or not at all,
/// after CheckOutputFile(path, policy, own_earlier_output).
void WriteCohortReport(const BatchSummary& summary, const std::string& out_dir,
                       const OutputPolicy& policy, bool own_earlier_output);

}  // namespace spine
