#pragma once
/// @file
/// The exit codes of ../shared/spec/FORMAT.md, named once: the command line returns them, and a
/// result states its own (Result::exit_code) in these terms.

namespace leverarm {

inline constexpr int kExitOk = 0;          ///< done, and the solution passes its tests
inline constexpr int kExitTestFailed = 1;  ///< done, but a test fails (or rows were set aside unasked)
inline constexpr int kExitBadInput = 2;    ///< bad input or usage: nothing written
inline constexpr int kExitNoSolution = 3;  ///< no usable solution: what is undetermined, or why it failed
inline constexpr int kExitInternal = 4;    ///< an internal error

}  // namespace leverarm
