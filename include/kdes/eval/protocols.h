#pragma once
// Train/test splits of the papers' evaluation protocols on the RGB-D Object Dataset.
//
//   instance-lso         instance recognition, leave-sequence-out: train on videos 1 and 4
//                        (30 and 60 degrees), test on video 2 (45 degrees). One split.
//   instance-acf         instance recognition, alternating contiguous frames (covariance
//                        paper): each video of an instance is cut into 3 contiguous thirds
//                        (9 sequences per instance with 3 videos); per trial, 7 random
//                        sequences of each instance train and the other 2 test.
//   category             category recognition: per category, one random instance is the
//                        test set and the others train; categories with a single instance
//                        cannot be held out and are left out (reported in `excluded`).
//   category-subsampled  the category protocol restricted to n random categories, for
//                        n = 2 .. N (one curve point per n, `trials` splits each).
//
// Every split is a pure function of the frame ids and the seed; trial t uses
// core::deriveSeed(seed, t), so trials are reproducible one by one.
#include <cstdint>
#include <string>
#include <vector>

#include "kdes/frames/frame_id.h"

namespace kdes::eval {

/// \brief The evaluation protocols (see the header comment).
enum class Protocol { InstanceLSO, InstanceACF, Category, CategorySubsampled };
/// \brief What is recognised: the category or the instance.
enum class LabelKind { Category, Instance };

/// \brief The protocol named "instance-lso", "instance-acf", "category" or "category-subsampled".
/// \throws std::invalid_argument for any other name.
Protocol parseProtocol(const std::string& name);  ///< throws std::invalid_argument listing the names
/// \brief The name of a protocol, as parseProtocol() reads it ("?" outside the enum).
std::string protocolName(Protocol p);
/// \brief Parses a label kind.
/// \throws std::invalid_argument for any other name.
LabelKind parseLabelKind(const std::string& name);  ///< "category" or "instance"
/// \brief "category" or "instance".
std::string labelKindName(LabelKind k);
/// \brief The label a protocol predicts: instance for the instance protocols, category otherwise.
LabelKind protocolLabel(Protocol p);

/// \brief The label string of a frame: its category or its instance name ("apple_1").
std::string labelOf(const frames::FrameId& id, LabelKind kind);

/// \brief One train/test split of a protocol.
struct Split {
  std::string name;               ///< e.g. "category trial 3", "instance-lso"
  std::vector<int> train, test;   ///< indices into the frame list, ascending
  std::uint64_t seed = 0;         ///< the seed this split was drawn with (0: deterministic)
  int num_categories = 0;         ///< category-subsampled: n; 0 otherwise
  std::vector<std::string> excluded;  ///< categories/instances that could not take part, with why
};

/// \brief Trial count, seed and category limit of the random protocols.
struct ProtocolOptions {
  /// \brief Number of random trials.
  int trials = 10;            ///< instance-acf, category, category-subsampled (per n)
  /// \brief Base seed; trial t uses core::deriveSeed(seed, t).
  std::uint64_t seed = 1;
  int max_categories = 0;     ///< category-subsampled: largest n (0 = all categories)
};

/// \brief Validation folds inside a set of TRAINING frames, for the choices a classifier makes
/// on its training data (ObjectClassifier's late-fusion and automatic block weights).
/// \return one group id per frame.
///
/// Category labels: by instance, so that a fold holds objects the
/// rest has not seen (as the category protocol tests): each category's instances, in
/// natural order, go round-robin to `folds` groups (the depth-only data has one video,
/// so folds by video do not exist there). Instance labels: the frame's video.
/// \throws std::invalid_argument when folds < 2.
std::vector<int> validationGroups(const std::vector<frames::FrameId>& frames, LabelKind label, int folds = 3);

/// \brief The splits of `protocol` over `frames`.
/// \param frames the frame ids; split indices refer to this list.
/// \param protocol the protocol.
/// \param options trials, seed, max_categories.
/// \return the splits, in trial order.
/// \throws std::invalid_argument when the data
/// cannot support the protocol (e.g. no frames, no video 2 for instance-lso, fewer than two
/// categories with two instances for category), with a message saying what is missing.
std::vector<Split> makeSplits(const std::vector<frames::FrameId>& frames, Protocol protocol,
                              const ProtocolOptions& options = ProtocolOptions());

}  // namespace kdes::eval
