#pragma once
// kdes_train's memory budget (--memory-limit) and what a run needs under it.
//
// The budget: a size ("512M", "4G", "1.5G", "2000000000"; K, M, G, T are binary: KiB,
// MiB, GiB, TiB) or "auto" (the default): 80 % of MemAvailable in /proc/meminfo, or, where
// that cannot be read, 80 % of the physical memory (sysconf). It bounds the data a run
// holds (features, design matrices, solver state), not the bare process (about 86 MiB).
//
// The in-memory path needs (inMemoryTrainingBytes), for F = frames x (sum of the chosen
// descriptors' dimensions) x 4 bytes:
//   the chosen features F
//   + with a model to train (--save-model, or no --protocol): F more (the model's design
//     matrix of every frame beside the features); otherwise one descriptor block of every
//     frame (the single-descriptor rows' design copies; the combination is built in place)
//   + the solver: W (dimensions x classes doubles) and per frame and class a few doubles.
// The out-of-core path needs the solver's state plus, per store row of a block, the
// largest descriptor's raw row and the block's features and design columns
// (pipeline::StoreDesignBlocks::bytesPerRow); the block is as many rows as the rest of
// the budget holds, at least one.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace kdes::eval {

/// \brief Parses a --memory-limit value (see the header comment); 0 means "auto".
/// \throws OptionError naming the value when it is not a size > 0 or "auto".
std::uint64_t parseMemoryLimit(const std::string& text);
/// \brief The "auto" budget: 80 % of MemAvailable (/proc/meminfo), else of the physical memory.
std::uint64_t autoMemoryBudget();
/// \brief "512 MiB", "1.2 GiB", "37 KiB", "900 B".
std::string formatBytes(std::uint64_t bytes);

/// \brief What the in-memory path needs for `frames` frames of descriptors of `dims`
/// dimensions with `classes` classes (see the header comment).
/// \param with_model a model is trained on every frame (its design matrix beside the features).
std::uint64_t inMemoryTrainingBytes(std::size_t frames, const std::vector<Eigen::Index>& dims, int classes,
                                    bool with_model);

}  // namespace kdes::eval
