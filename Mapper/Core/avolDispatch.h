// avolDispatch.h: from the run-time scalar type of a view to a typed call, once per frame.
#ifndef avolDispatch_h
#define avolDispatch_h

#include "avolFrame.h"

namespace avol
{

/// Calls f(T{}) with T the element type of a gray-value view.
template <class F>
decltype(auto) DispatchScalar(ScalarType type, F&& f)
{
  switch (type)
  {
    case ScalarType::UInt8:
      return f(std::uint8_t{});
    case ScalarType::Int16:
      return f(std::int16_t{});
    case ScalarType::UInt16:
      return f(std::uint16_t{});
    case ScalarType::Float32:
    default:
      return f(float{});
  }
}

/// Calls f(T{}) with T the element type of a label view.
template <class F>
decltype(auto) DispatchLabel(LabelType type, F&& f)
{
  switch (type)
  {
    case LabelType::UInt8:
      return f(std::uint8_t{});
    case LabelType::UInt16:
      return f(std::uint16_t{});
    case LabelType::Int16:
      return f(std::int16_t{});
    case LabelType::Int32:
    default:
      return f(std::int32_t{});
  }
}

} // namespace avol

#endif
