#pragma once

/// @file
/// @brief Checks shared by the mappers' fit.

#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>

#include <span>

namespace duet::detail {

/// Throws InvalidArgument unless `inputs` and `outputs` are equally many, non-empty, finite
/// sequences with matching frame counts and consistent dimensions.
inline void require_sequences(std::span<const Matrix> inputs, std::span<const Matrix> outputs,
                              const char* where) {
  require(!inputs.empty(), where, "no sequences (expected at least one)");
  require(inputs.size() == outputs.size(), where, inputs.size(), " input sequences and ",
          outputs.size(), " output sequences (expected as many of each)");
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string in = message("input sequence ", i);
    const std::string out = message("output sequence ", i);
    require_frames(inputs[i], where, in.c_str());
    require_frames(outputs[i], where, out.c_str());
    require(inputs[i].cols() == outputs[i].cols(), where, "sequence ", i, " has ",
            inputs[i].cols(), " input frames and ", outputs[i].cols(),
            " output frames (expected the same count)");
    require(inputs[i].rows() == inputs[0].rows(), where, "input sequence ", i, " has ",
            inputs[i].rows(), " channels (expected ", inputs[0].rows(), ")");
    require(outputs[i].rows() == outputs[0].rows(), where, "output sequence ", i, " has ",
            outputs[i].rows(), " channels (expected ", outputs[0].rows(), ")");
  }
}

/// Stacks the columns of all sequences side by side.
inline Matrix concatenate(std::span<const Matrix> sequences) {
  Index total = 0;
  for (const Matrix& s : sequences) total += s.cols();
  Matrix all(sequences.front().rows(), total);
  Index at = 0;
  for (const Matrix& s : sequences) {
    all.middleCols(at, s.cols()) = s;
    at += s.cols();
  }
  return all;
}

}  // namespace duet::detail
