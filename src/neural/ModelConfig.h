#pragma once
// The model configuration (docs/model.md): which designer and attention kind, and their sizes, read
// from and written to JSON. Torch-free, so the CLI and the model file share it without LibTorch
// in their headers.

#include <cstdint>
#include <string>
#include <vector>

#include "environment/ReturnRule.h"  // ModelConfig::returns: who decides when a UAV goes back
#include "planning/Designers.h"       // the designers and their names, shared with the CLI

namespace autowpt::neural {

/// The trajectory designers, policy = encoder + decoder (planning/Designers.h, docs/model.md).
using planning::Designer;

/// The attention kind of a designer's attention. ATOM's is its encoder's self-attention; the
/// others' encoders have none, so theirs is the decoder's glimpse (docs/model.md, Policy.h):
///   atom × msa   : the paper's ATOM (multi-head scaled dot product, `heads` heads)
///   atom × luong : every encoder layer single-head multiplicative, score h_iᵀ W h_j
///   atom × area  : every encoder layer attends over nodes and grid areas (Li et al. 2019)
///   gnn  × msa   : ATOM's decoder as it is (scaled dot-product glimpse, `glimpse_heads` heads)
///   pn, gpn × additive : the pointer network's own glimpse v·tanh(W1 e_j + W2 q) (their default)
///   pn, gpn, gnn × msa | luong | area : that glimpse replaced by the kind named, over the
///                  allowed nodes (area: and over the grid areas with an allowed member)
///   gnn × additive : ATOM's decoder with the additive glimpse
/// The pointer itself is the designer's own (ATOM: C·tanh(q·k/√d); pn, gpn: C·tanh(v·tanh(…))).
enum class Attention { Msa, Luong, Area, Additive };

enum class Pooling { Mean, Sum, Max };
enum class FeatureSet {
  Paper,  ///< [x/S, y/S, D/C_max] as in the paper
  Full    ///< plus e_i/E_max (the default: the battery constraint depends on it)
};

/// A size-invariant local term added to the pointer logits (ELG/DAR-style):
/// u_j = C·tanh(c_j) + w·b_j with d_j the distance from the current node to candidate j (depot
/// included) and d_(k) the distance to the k-th nearest allowed candidate (the farthest allowed
/// one when fewer are allowed), so b_j has no unit and no N.
enum class LocalTerm {
  None,
  Linear,  ///< b_j = −d_j / d_(k) for the k nearest allowed, −1 beyond them
  Log      ///< b_j = −ln(max(d_j / d_(k), 10⁻³)) for the k nearest allowed, 0 beyond them
};


struct ModelConfig {
  Designer designer = Designer::Atom;
  Attention attention = Attention::Msa;
  int embeddingDim = 128;      ///< d
  int lstmHidden = 128;        ///< pn, gpn: the LSTM decoder's hidden size
  int layers = 3;              ///< L encoder layers (self-attention; gnn, gpn: message passing)
  int heads = 8;               ///< encoder attention heads
  int feedForwardDim = 512;    ///< FF width (ReLU)
  double commRangeM = 100.0;   ///< graph edges join IoTDs within this range …
  int nearestK = 0;            ///< … or, when > 0, each IoTD's k nearest (symmetrised)
  Pooling pooling = Pooling::Mean;
  FeatureSet features = FeatureSet::Full;
  int glimpseHeads = 1;        ///< decoder glimpse: 1 as in the paper, or multi-head
  double tanhClip = 10.0;      ///< pointer logits C·tanh(·)
  LocalTerm localTerm = LocalTerm::None;
  int localK = 50;             ///< k of the local term
  double localWeight = 0.0;    ///< w's initial value (w is learned); 0 plans exactly as without the term
  /// ESF (entropy-stable scaling): > 0 multiplies the encoder's attention logits, and with
  /// esfDecoder the decoder glimpse's, by max(1, ln(N + 1) / ln(esfTrainN + 1)) for an instance
  /// of N IoTDs; 1 at and below the trained size, so nothing changes there.
  int esfTrainN = 0;
  bool esfDecoder = true;
  /// Neighbour attention for large fields (a decode-time option, `model set`): for an instance
  /// of more than sparseFromN IoTDs, each node of an msa encoder attends to the depot, itself and
  /// its sparseK nearest nodes instead of all N + 1 (0: always all). Full attention costs N²
  /// (N = 10 000: 10 s of a 14 s plan); near a node the field looks as at the trained sizes.
  /// With sparseK = N − 1 it is full attention, computed another way (a test).
  int sparseK = 0;
  int sparseFromN = 5000;
  /// Returns that follow from the state (Forced, Implied): a return is never a learned choice,
  /// and every decode of such a model is cut into routes by the optimal split (search/Split.h),
  /// which ends the routes where the visiting order says. Imitation learns the order alone.
  /// Under Implied a teacher's tour replays unchanged (every IoTD a fresh UAV can serve stays
  /// allowed); under Forced the replay must pull forward IoTDs that fit.
  ReturnRule returns = ReturnRule::Chosen;
  /// pn: each node's linear embedding layer-normalised (no parameters). Without it the signal
  /// from the node the UAV is at reaches the pointer through several small linear maps, the
  /// LSTM's gradient is about 1/200 of gpn's, and pn does not learn (measured at N = 20: flat at
  /// 65 000 J for 24 epochs; normalised, 40 600 J after 16). Model files written before it
  /// existed read as false, and plan as they always did.
  bool embeddingNorm = true;
  /// ATOM's trajectory decoder sees what a return depends on besides the current route: the
  /// remaining work (unserved data / C_max, unserved hover energy / E_max, unserved count / N)
  /// and the distance home / S, through a linear map into the pointer's query that starts at
  /// zero, so that a trained model given it plans exactly as before and fine-tuning learns it
  /// (lab/returns: the teacher's returns are predictable from these).
  bool returnContext = false;
  bool returnsFollowTheState() const { return returns != ReturnRule::Chosen; }

  int featureCount() const { return features == FeatureSet::Full ? 4 : 3; }
  /// Whether the decoder is the LSTM pointer decoder (pn, gpn) rather than ATOM's.
  bool pointerDecoder() const { return designer == Designer::PointerNetwork || designer == Designer::GraphPointerNetwork; }
  /// The ESF factor for an instance of `iotds` IoTDs (1 when ESF is off).
  double esfFactor(std::int64_t iotds) const;
  /// Whether an instance of `iotds` IoTDs gets neighbour attention in the encoder.
  bool sparseEncoder(std::int64_t iotds) const { return sparseK > 0 && attention == Attention::Msa && designer == Designer::Atom && iotds > sparseFromN; }
  bool operator==(const ModelConfig&) const = default;
};

/// The registry's names, in the order the paper lists them.
std::vector<std::string> designerNames();   ///< atom, pn, gnn, gpn
std::vector<std::string> attentionNames();  ///< msa, luong, area, additive
std::string designerName(Designer designer);
std::string attentionName(Attention attention);
/// The designer of a name; InputError naming `field` and listing the known names otherwise.
Designer designerByName(const std::string& name, const std::string& source, const std::string& field);

/// Parses a config document; unknown keys, wrong types and invalid values throw InputError
/// naming `source` and the field. Missing keys keep their defaults.
ModelConfig readModelConfig(const std::string& json, const std::string& source);
std::string writeModelConfig(const ModelConfig& config);

/// The config with `key=value` assignments applied (keys and values as in the JSON; numbers,
/// strings and booleans written plainly): `autowpt model set`. Throws InputError as
/// readModelConfig does, naming `source`.
ModelConfig withAssignments(const ModelConfig& config, const std::vector<std::string>& assignments,
                            const std::string& source);

}  // namespace autowpt::neural
