// avolSortedUnion.h: the union of two sorted lists of distinct values, in chunks that threads
// can merge independently (the sparse labels' distinct values, vtkAttributedVolumeMapper).
//
// @code
//   const std::vector<T> splits = UnionSplits(a, b, grain);
//   for (std::size_t c = 0; c <= splits.size(); ++c) // any order, on any thread
//     UnionChunk(a, b, splits, c, out[c]);            // out[0], out[1], ... concatenated: a | b
// @endcode
#ifndef avolSortedUnion_h
#define avolSortedUnion_h

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <utility>
#include <vector>

namespace avol
{

/// Where to cut the union of a and b (each sorted, without repeats) into chunks of at most
/// `grain` values (grain >= 2): increasing values s_0 < s_1 < ...; chunk c holds the values v
/// of both lists with s_(c-1) <= v < s_c (chunk 0 from the lists' start, the last to their
/// end). Every (grain / 2)-th value of *each* list is a cut, so a chunk holds at most grain / 2
/// values of either list, whatever the lists are: disjoint (labels that grow in scan order, as
/// from connected-component labelling), one short and one long, interleaved or equal. (Cuts at
/// one list's values alone left the whole other list in one chunk when it lay beyond them.)
template <class T>
std::vector<T> UnionSplits(const std::vector<T>& a, const std::vector<T>& b, std::size_t grain)
{
  const std::size_t step = std::max<std::size_t>(grain / 2, 1);
  auto every = [step](const std::vector<T>& x) {
    std::vector<T> cuts;
    cuts.reserve(x.size() / step);
    for (std::size_t i = step; i < x.size(); i += step)
    {
      cuts.push_back(x[i]);
    }
    return cuts;
  };
  const std::vector<T> ca = every(a), cb = every(b);
  std::vector<T> splits;
  splits.reserve(ca.size() + cb.size());
  std::set_union(ca.begin(), ca.end(), cb.begin(), cb.end(), std::back_inserter(splits));
  return splits;
}

/// Chunk c (0 to splits.size()) of the union of a and b, appended to `out`: the values of
/// [splits[c - 1], splits[c]) of either list, once each, in order.
template <class T>
void UnionChunk(const std::vector<T>& a, const std::vector<T>& b, const std::vector<T>& splits, std::size_t c,
  std::vector<T>& out)
{
  auto range = [&splits, c](const std::vector<T>& x) {
    const auto begin = c == 0 ? x.begin() : std::lower_bound(x.begin(), x.end(), splits[c - 1]);
    const auto end = c == splits.size() ? x.end() : std::lower_bound(begin, x.end(), splits[c]);
    return std::make_pair(begin, end);
  };
  const auto ra = range(a), rb = range(b);
  out.reserve(out.size() + std::size_t((ra.second - ra.first) + (rb.second - rb.first)));
  std::set_union(ra.first, ra.second, rb.first, rb.second, std::back_inserter(out));
}

} // namespace avol

#endif
