// The kernels for std::uint16_t gray values (one translation unit per gray type: they compile in parallel).
#include "avolKernels.h"

namespace avol
{
namespace detail
{
template RayCaster::TileKernel SelectForGray<std::uint16_t>(const Frame&, bool, bool, bool, const char*&);
} // namespace detail
} // namespace avol
