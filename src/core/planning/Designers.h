#pragma once
// The neural designers, the paper's ATOM and its three competitors, by the names --solver, model
// files and the experiments use: one table, torch-free, so that the CLI knows a neural solver
// before it loads the plugin that plans with it (neural/ModelConfig.h reads the same table).

#include <string>
#include <utility>
#include <vector>

namespace autowpt::planning {

enum class Designer {
  Atom,                ///< graph-transformer encoder + trajectory decoder (the paper's)
  PointerNetwork,      ///< pn: linear node embedding + LSTM pointer decoder
  Gnn,                 ///< gnn: message-passing encoder + the trajectory decoder
  GraphPointerNetwork  ///< gpn: message-passing encoder + LSTM pointer decoder
};

/// Every designer and its name, in the order --help and the experiments list them.
inline const std::vector<std::pair<Designer, std::string>>& designerTable() {
  static const std::vector<std::pair<Designer, std::string>> table = {
      {Designer::Atom, "atom"}, {Designer::PointerNetwork, "pn"}, {Designer::Gnn, "gnn"}, {Designer::GraphPointerNetwork, "gpn"}};
  return table;
}

}  // namespace autowpt::planning
