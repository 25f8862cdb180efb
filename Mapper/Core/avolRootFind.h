// avolRootFind.h: locating a surface between two samples (paper §2.3).
//
// Every finder works on a bracket: a function f on s in [0, 1] (the segment P_{i-1} -> P_i)
// with f(0) < 0 <= f(1), where f is "inside-ness": (g - t) signed so that the object is where
// f >= 0. All finders are bounded (MaxSteps evaluations at most, and they stop once the bracket
// is narrower than MinWidth), so no input makes them loop; NaN values of f are treated as
// "outside", which keeps the bracket valid.
#ifndef avolRootFind_h
#define avolRootFind_h

#include <cmath>

namespace avol
{

struct RootResult
{
  double S = 1;  ///< the surface parameter in [0, 1]
  int Steps = 0; ///< evaluations of f made
};

/// The paper's linear step: s = (t - g_{i-1}) / (g_i - g_{i-1}) = -f0 / (f1 - f0), guarded
/// against a plateau (f0 == f1 cannot bracket, but callers may pass it: s = 1 then) and
/// infinite ends (a gray value of +-Inf), where the quotient is inf / inf: the line's root
/// tends to the finite end (halfway between two infinite ones).
inline double LinearRoot(double f0, double f1)
{
  const double den = f1 - f0;
  if (!(den > 0))
  {
    return 1.0;
  }
  const double s = -f0 / den;
  if (std::isnan(s))
  {
    return std::isinf(f0) ? (std::isinf(f1) ? 0.5 : 1.0) : 0.0;
  }
  return s < 0 ? 0 : (s > 1 ? 1 : s);
}

/// Bisection until |f| < tol.
template <class F>
RootResult Bisect(const F& f, double tol, int maxSteps, double minWidth)
{
  double lo = 0, hi = 1;
  RootResult r;
  while (r.Steps < maxSteps && hi - lo > minWidth)
  {
    const double mid = 0.5 * (lo + hi);
    const double v = f(mid);
    ++r.Steps;
    if (std::fabs(v) < tol)
    {
      r.S = mid;
      return r;
    }
    const bool inside = v >= 0; // NaN: outside
    hi = inside ? mid : hi;
    lo = inside ? lo : mid;
  }
  r.S = 0.5 * (lo + hi);
  return r;
}

/// Regula falsi with the Illinois modification: superlinear on smooth profiles, and never
/// slower than a few bisections on bad ones (the retained end's value is halved each time the
/// same end is kept twice). f0 = f(0) < 0 and f1 = f(1) >= 0 are the known end values. When
/// the steps run out, the result is the last estimate (one end of the final bracket; with no
/// step, the linear root): the bracket's midpoint was worse than the linear step it started
/// from when only a step or two were allowed.
template <class F>
RootResult Illinois(const F& f, double f0, double f1, double tol, int maxSteps, double minWidth)
{
  double a = 0, b = 1, fa = f0, fb = f1;
  int side = 0;
  RootResult r;
  r.S = LinearRoot(f0, f1);
  while (r.Steps < maxSteps && b - a > minWidth)
  {
    const double den = fb - fa;
    double c = den > 0 ? (a * fb - b * fa) / den : 0.5 * (a + b);
    // Keep the estimate strictly inside the bracket (rounding near a tiny bracket).
    if (!(c > a && c < b))
    {
      c = 0.5 * (a + b);
    }
    const double fc = f(c);
    ++r.Steps;
    r.S = c;
    if (std::fabs(fc) < tol)
    {
      return r;
    }
    if (fc >= 0)
    {
      b = c;
      fb = fc;
      if (side == 1)
      {
        fa *= 0.5;
      }
      side = 1;
    }
    else
    {
      a = c;
      fa = std::isnan(fc) ? fa : fc;
      if (side == -1)
      {
        fb *= 0.5;
      }
      side = -1;
    }
  }
  return r;
}

} // namespace avol

#endif
