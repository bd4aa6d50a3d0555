#include "pipeline/cohort_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "anatomy/curve_segment.h"
#include "anatomy/level.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "pipeline/patient_chain.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

std::vector<const PatientOutcome*> Successful(const BatchSummary& s) {
  std::vector<const PatientOutcome*> out;
  for (const PatientOutcome& p : s.patients) {
    if (p.status == "done" || p.status == "skipped") out.push_back(&p);
  }
  return out;
}

CohortCell Stat(const std::vector<double>& v) {
  CohortCell c;
  c.n = static_cast<int>(v.size());
  if (c.n == 0) return c;
  double sum = 0.0;
  for (double x : v) sum += x;
  c.mean = sum / c.n;
  if (c.n > 1) {
    double ss = 0.0;
    for (double x : v) ss += (x - c.mean) * (x - c.mean);
    c.sd = std::sqrt(ss / (c.n - 1));
  }
  return c;
}

// Mean ± SD of a number over the patients that have it.
CohortCell NumberStat(const std::vector<const PatientOutcome*>& patients, const std::string& key) {
  std::vector<double> v;
  for (const PatientOutcome* p : patients) {
    const auto it = p->numbers.find(key);
    if (it != p->numbers.end()) v.push_back(it->second);
  }
  return Stat(v);
}

CohortCell Count(int n, int count) {
  CohortCell c;
  c.n = n;
  c.mean = count;
  c.is_count = true;
  return c;
}

bool AnyValue(const CohortTable& t) {
  for (const CohortTableRow& r : t.rows) {
    for (const CohortCell& c : r.cells) {
      if (c.n > 0 && !c.is_count) return true;
    }
  }
  return false;
}

std::string Format(const CohortCell& c, int digits) {
  if (c.n == 0) return "–";
  char text[64];
  if (c.is_count) {
    std::snprintf(text, sizeof text, "%d of %d", static_cast<int>(c.mean), c.n);
  } else if (c.n == 1) {
    std::snprintf(text, sizeof text, "%.*f", digits, c.mean);
  } else {
    std::snprintf(text, sizeof text, "%.*f ± %.*f", digits, c.mean, digits, c.sd);
  }
  return text;
}

std::string TargetTitle(const std::string& target) {
  if (target == "ik") return "Marker IK (avatar driven by the skin markers)";
  if (target == "bend") return "Standing-stiffness bend (Table 1 of Petit 2004)";
  return "Personalised bend (fitted segment factors)";
}

}  // namespace

std::vector<CohortTable> MakeCohortTables(const BatchSummary& summary) {
  const std::vector<const PatientOutcome*> patients = Successful(summary);
  std::vector<CohortTable> tables;

  CohortTable alpha{"stiffness",
                    "Segment stiffness factors α (layout of Petit et al. 2004, Table 3)",
                    {"α", "α SD (fit)", "well determined", "flexible", "nominal", "rigid"},
                    {}};
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    const std::string seg = SegmentAbbreviation(static_cast<SegmentKind>(k));
    const std::string key = "alpha_" + seg;
    int fitted = 0, well = 0;
    std::map<std::string, int> classes;
    for (const PatientOutcome* p : patients) {
      if (!p->numbers.count(key)) continue;
      ++fitted;
      const auto wd = p->numbers.find(key + "_well_determined");
      well += wd != p->numbers.end() && wd->second > 0.5;
      const auto cls = p->labels.find(key + "_class");
      if (cls != p->labels.end()) ++classes[cls->second];
    }
    alpha.rows.push_back({SegmentName(static_cast<SegmentKind>(k)),
                          {NumberStat(patients, key), NumberStat(patients, key + "_sd"),
                           Count(fitted, well), Count(fitted, classes["flexible"]),
                           Count(fitted, classes["nominal"]), Count(fitted, classes["rigid"])}});
  }
  tables.push_back(alpha);

  tables.push_back({"ferguson_cost",
                    "Ferguson cost, sum over both films of squared differences (deg²)",
                    {"before (Table 1 stiffness)", "after (personalised)"},
                    {{"All",
                      {NumberStat(patients, "ferguson_cost_before_deg2"),
                       NumberStat(patients, "ferguson_cost_after_deg2")}}}});
  tables.push_back({"avatar",
                    "Avatar marker error: skin markers against the X-ray markers (mm)",
                    {"before correction", "after correction"},
                    {{"All",
                      {NumberStat(patients, "avatar_marker_before_mm"),
                       NumberStat(patients, "avatar_marker_after_mm")}}}});
  tables.push_back(
      {"ik",
       "Marker IK over the trials",
       {"frames converged", "frames failed", "frames/s", "marker RMS (mm)"},
       {{"All",
         {NumberStat(patients, "ik_frames_converged"), NumberStat(patients, "ik_frames_failed"),
          NumberStat(patients, "ik_frames_per_s"), NumberStat(patients, "ik_marker_rms_mm")}}}});

  const std::vector<std::string> metrics = ChainScoreMetrics();
  for (const std::string& target : ChainScoreTargets()) {
    for (const char* side : {"left", "right"}) {
      CohortTable t;
      t.id = target + "_" + side;
      t.title = TargetTitle(target) + " against the " + side +
                " bending reconstructions (layout of the 2023 paper's Tables 2-3)";
      t.columns = {"3D (mm)",     "AP (mm)",      "ML (mm)",  "IS (mm)",
                   "coronal (°)", "sagittal (°)", "axial (°)"};
      for (Level v = 0; v <= kNumVertebrae; ++v) {
        const std::string row = v < kNumVertebrae ? LevelName(v) : "All";
        const std::string prefix = t.id + (v < kNumVertebrae ? "_" + row : "");
        CohortTableRow r{row, {}};
        for (const std::string& m : metrics)
          r.cells.push_back(NumberStat(patients, prefix + "_" + m));
        t.rows.push_back(r);
      }
      tables.push_back(t);
    }
  }
  std::vector<CohortTable> kept;
  for (CohortTable& t : tables) {
    if (AnyValue(t)) kept.push_back(std::move(t));
  }
  return kept;
}

std::string CohortTablesToMarkdown(const BatchSummary& summary,
                                   const std::vector<CohortTable>& tables) {
  const int n = static_cast<int>(Successful(summary).size());
  std::ostringstream md;
  md << "# Cohort report\n\n"
     << n << " of " << summary.patients.size()
     << " patients with results (status done or unchanged). Each cell is the mean ± SD over "
        "the patients that have the number (sample SD, n - 1); a patient's vertebral error is "
        "its absolute error at that vertebra, its \"All\" the mean absolute error over T1-L5. "
        "The numbers are in summary.csv (one row per patient) and in long form in cohort.csv.\n";
  for (const CohortTable& t : tables) {
    md << "\n## " << t.title << "\n\n| | n |";
    for (const std::string& c : t.columns) md << " " << c << " |";
    md << "\n|---|---|";
    for (size_t c = 0; c < t.columns.size(); ++c) md << "---|";
    md << "\n";
    const int digits = t.id == "ik" ? 1 : 2;
    for (const CohortTableRow& r : t.rows) {
      int rn = 0;
      for (const CohortCell& c : r.cells) rn = std::max(rn, c.n);
      md << "| " << r.name << " | " << rn << " |";
      for (const CohortCell& c : r.cells) md << " " << Format(c, digits) << " |";
      md << "\n";
    }
  }
  return md.str();
}

std::string CohortTablesToCsv(const std::vector<CohortTable>& tables) {
  std::ostringstream csv;
  csv << "table,row,column,n,mean,sd\n";
  char mean[32], sd[32];
  for (const CohortTable& t : tables) {
    for (const CohortTableRow& r : t.rows) {
      for (size_t c = 0; c < r.cells.size(); ++c) {
        const CohortCell& cell = r.cells[c];
        if (cell.n == 0) continue;
        std::snprintf(mean, sizeof mean, "%.9g", cell.mean);
        std::snprintf(sd, sizeof sd, "%.9g", cell.sd);
        csv << CsvRow(
            {t.id, r.name, t.columns[c], std::to_string(cell.n), mean, cell.is_count ? "" : sd});
      }
    }
  }
  return csv.str();
}

std::vector<std::string> CohortReportFiles(const std::string& out_dir) {
  return {(fs::path(out_dir) / "cohort.md").string(), (fs::path(out_dir) / "cohort.csv").string()};
}

void WriteCohortReport(const BatchSummary& summary, const std::string& out_dir,
                       const OutputPolicy& policy, bool own_earlier_output) {
  const std::vector<CohortTable> tables = MakeCohortTables(summary);
  const std::vector<std::string> files = CohortReportFiles(out_dir);
  for (const std::string& f : files) CheckOutputFile(f, policy, own_earlier_output);
  WriteFileAtomically(files[0], CohortTablesToMarkdown(summary, tables));
  WriteFileAtomically(files[1], CohortTablesToCsv(tables));
}

}  // namespace spine
