#pragma once
// The paper's Table 2 layout: per session, reference vs breathcam (mean ± SD)
// vs the paper's own result, and the RMSD rows. Shared by validate and demo.
#include <optional>
#include <string>
#include <vector>

#include "app/paper_table2.h"
#include "breath/breath_analysis.h"
#include "io/types.h"

namespace breathcam::app {

struct Row {
  std::string name;
  std::optional<Reference> reference;
  std::optional<PaperRow> paper;
  std::optional<BreathSummary> result;  // empty: failed
  std::string error;
};

// RMSD over the rows where both are present, and the worst Vt error.
struct Rmsd {
  double vt = 0, rr = 0, it = 0;
  int n_vt = 0, n_rr = 0, n_it = 0;
  double worst_vt = 0;
  void add(double ref_vt, double ref_rr, double ref_it, const std::optional<double>& vt,
           const std::optional<double>& rr, const std::optional<double>& it);
  std::optional<double> get(double sum, int n) const;
};

/// Prints the table for one method (title line first) and fills the RMSDs.
void print_table(const std::string& title, const std::vector<Row>& rows, Rmsd& ours, Rmsd& paper);
std::string num(const char* format, double v);

}  // namespace breathcam::app
