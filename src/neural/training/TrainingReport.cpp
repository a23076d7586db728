#include "neural/training/TrainingReport.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <sstream>

#include "io/Csv.h"
#include "render/LineChart.h"

namespace autowpt::neural {

const char* trainingLogHeader() {
  return "epoch,seconds,actor_lr,mean_reward,baseline,actor_loss,critic_loss,grad_norm,skipped_steps,validation_energy_j,validation_uavs,"
         "heldout_loss\n";
}

std::string trainingLogRow(const EpochSummary& s) {
  return fmt::format("{},{:.3f},{:.6g},{:.6f},{:.6f},{:.6g},{:.6g},{:.6g},{},{:.3f},{:.3f},{:.6g}\n", s.epoch, s.seconds, s.actorLr,
                     s.meanReward, s.meanBaseline, s.actorLoss, s.criticLoss, s.gradNorm, s.skippedSteps,
                     s.validationEnergyJ, s.validationUavs, s.heldoutLoss);
}

double logField(const std::string& header, const std::string& row, const std::string& column) {
  const std::vector<std::string> names = io::splitPlainCsv(header), fields = io::splitPlainCsv(row);
  for (std::size_t k = 0; k < names.size() && k < fields.size(); ++k)
    if (names[k] == column) return std::stod(fields[k]);
  return NAN;
}

EpochProgress::EpochProgress(std::ostream& progress, bool terminal, int epoch, int batches, Clock::time_point epochStart)
    : progress_(progress), terminal_(terminal), epoch_(epoch), batches_(batches), start_(Clock::now()), lastLine_(epochStart) {}

void EpochProgress::batchDone(int batch, double reward, double loss) {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double eta = elapsed / (batch + 1) * (batches_ - batch - 1);
  if (terminal_) {
    const int width = 30, filled = width * (batch + 1) / batches_;
    progress_ << fmt::format("\repoch {} [{}{}] {}/{} reward {:.4f} loss {:.4g} ETA {:.0f} s   ", epoch_,
                             std::string(static_cast<std::size_t>(filled), '#'), std::string(static_cast<std::size_t>(width - filled), '.'),
                             batch + 1, batches_, reward, loss, eta)
              << std::flush;
  } else if (std::chrono::duration<double>(Clock::now() - lastLine_).count() >= 30.0 && batch + 1 < batches_) {
    lastLine_ = Clock::now();
    progress_ << fmt::format("epoch {}: batch {}/{}, ETA {:.0f} s\n", epoch_, batch + 1, batches_, eta) << std::flush;
  }
}

void EpochProgress::finish() {
  if (terminal_) progress_ << "\n";
}

int selectedEpoch(const std::vector<double>& validation, const std::string& selection) {
  if (validation.empty()) return 0;
  if (selection == "last") return static_cast<int>(validation.size());
  if (selection == "average5") {
    int chosen = 0;
    double least = INFINITY;
    for (std::size_t end = 5; end <= validation.size(); ++end) {
      double mean = 0.0;
      for (std::size_t k = end - 5; k < end; ++k) mean += validation[k] / 5;
      if (mean < least) least = mean, chosen = static_cast<int>(end);
    }
    return chosen;
  }
  return static_cast<int>(std::min_element(validation.begin(), validation.end()) - validation.begin()) + 1;
}

std::string validationDescription(const TrainingConfig& c) {
  if (c.validationSets.empty()) return fmt::format("validation: {} instances of N = {}", c.validationSize, c.validationN);
  std::vector<std::string> sets;
  for (const auto& [count, n] : c.validationSets) sets.push_back(fmt::format("{} × N = {}", count, n));
  return fmt::format("validation: {}", fmt::join(sets, ", "));
}

std::string renderValidationCurve(const std::string& logCsv, const std::string& title, const std::string& path,
                                  const CurveMarks& marks) {
  render::LineChart chart{title, "epoch", "mean total energy, greedy (J)", {}, {}, {}, "", 0.0, 0.0};
  std::istringstream rows(logCsv);
  std::string line, header;
  std::getline(rows, header);
  while (std::getline(rows, line)) {
    chart.x.push_back(logField(header, line, "epoch"));
    chart.y.push_back(logField(header, line, "validation_energy_j"));
  }
  // The shortest lead of at most 3 epochs (4 points left after it at least) whose highest value
  // lies more than the rest's whole range above the rest.
  for (std::size_t lead = 1; lead <= 3 && lead + 4 <= chart.y.size(); ++lead) {
    const auto [lo, hi] = std::minmax_element(chart.y.begin() + static_cast<std::ptrdiff_t>(lead), chart.y.end());
    const double range = std::max(*hi - *lo, 1e-9 * std::abs(*hi));
    const double leadHigh = *std::max_element(chart.y.begin(), chart.y.begin() + static_cast<std::ptrdiff_t>(lead));
    if (leadHigh <= *hi + range) continue;
    chart.yLo = *lo - 0.08 * range;
    chart.yHi = *hi + 0.08 * range;
    chart.note = lead == 1 ? fmt::format("epoch {:g} ({:.0f} J) lies above the range drawn", chart.x.front(), chart.y.front())
                           : fmt::format("epochs {:g}–{:g} (up to {:.0f} J) reach above the range drawn", chart.x.front(),
                                         chart.x[lead - 1], leadHigh);
    break;
  }
  const std::string clipped = chart.note;
  if (!marks.validation.empty()) chart.note = marks.validation + (clipped.empty() ? "" : "; " + clipped);
  if (const int epoch = marks.selection.empty() ? 0 : selectedEpoch(chart.y, marks.selection); epoch > 0) {
    chart.markX = chart.x[static_cast<std::size_t>(epoch - 1)];
    chart.markLabel = fmt::format("best.pt: epoch {:g} ({})", chart.markX, marks.selection);
  }
  if (marks.yardstickJ > 0.0) chart.references.push_back({marks.yardstickLabel, marks.yardstickJ});
  render::renderLineChart(chart, path);
  return clipped;
}

}  // namespace autowpt::neural
