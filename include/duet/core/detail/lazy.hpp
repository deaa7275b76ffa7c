#pragma once

/// @file
/// @brief Internal: duet::detail::Lazy, the template parameter of a function that is a
/// template only so that it is compiled where it is called.

#include <type_traits>

namespace duet::detail {

/// @brief The parameter of `template <detail::Lazy = void>`: a function declared so is
/// compiled only in the translation units that call it.
///
/// The body of a non-template inline function is compiled in every translation unit that
/// includes its header, used or not, and so is every Eigen and Spectra function template it
/// calls: a fit's eigen-solvers, decompositions and products. The fits, and the helpers with such
/// bodies, are therefore function templates whose one parameter is `void` by default, so a
/// call is written as for an ordinary function (`pca.fit(frames)`) and nothing is compiled for
/// a class whose fit a translation unit never calls. The constraint keeps the parameter
/// `void`: `fit<int>` does not compile.
template <class T>
concept Lazy = std::is_void_v<T>;

}  // namespace duet::detail
