// static.lazy_fits: this translation unit includes every header of duet and calls nothing, so
// it must compile none of the fits' solvers (see CMakeLists.txt and core/detail/lazy.hpp).
#include <duet/duet.hpp>
