// avolPhantom.cxx: analytic phantoms with exact ground truth. See avolPhantom.h.
#include "avolPhantom.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>
#include <unordered_map>

namespace avol
{
namespace phantom
{
namespace
{

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Root refinement stops when the bracket is this small relative to max(|t|, shape size).
constexpr double kRootRelativeTolerance = 1e-12;
// Minimum sphere-tracing step, relative to the tube radius of a torus or helix: an entry-exit
// pair shorter than this is the only thing a ray can miss (a dip of ~1e-15 tube radii).
constexpr double kMinStepRelative = 1e-7;
// Every loop is bounded: a ray that would need more steps is cut off (never happens for the
// shapes here, whose surfaces contain no straight segments to run along).
constexpr int kMaxMarchSteps = 2000000;
constexpr int kMaxBisectionSteps = 400;
// Lengths (spacings, radii, pitches) and coordinates stay within these bounds, so that their
// squares and products are finite and normal doubles (a spacing of 1e300 or 1e-300 made every
// distance overflow or vanish: an all-background volume).
constexpr double kMaxLength = 1e100;
constexpr double kMinLength = 1e-100;
// |GaussianNoise| <= sqrt(-2 ln 2^-54) = 8.652 (its smallest uniform is 2^-54).
constexpr double kMaxNoiseDeviate = 8.66;
// The walk of a manual helix's centre curve within the grid's slab: at most this many voxels
// of index length (see ManualHelixVoxels), 5 million steps of 0.2.
constexpr double kMaxManualHelixLength = 1e6;
// Walk voxels are clamped to this index range (beyond it they are far off any grid).
constexpr double kMaxWalkIndex = 1 << 30;

double Square(double x)
{
  return x * x;
}

dvec3 ToLocal(const Shape& s, dvec3 p)
{
  return glm::transpose(s.rotation) * (p - s.center);
}

dvec3 ToLocalDirection(const Shape& s, dvec3 d)
{
  return glm::transpose(s.rotation) * d;
}

bool IsHelix(const Shape& s)
{
  return s.kind == ShapeKind::HelixTube || s.kind == ShapeKind::ManualHelix;
}

bool Finite(dvec3 v)
{
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// ---- Ellipsoid: exact distance by D. Eberly's robust bisection ------------------------------
// ("Distance from a Point to an Ellipse, an Ellipsoid, or a Hyperellipsoid", 2013). The closest
// point x of a query y (first octant, semi-axes sorted e0 >= e1 >= e2) is
// x_i = r_i y_i / (s + r_i) with r_i = (e_i / e_last)^2, where s is the unique root of a
// monotone function; bisection on it converges for inside and outside points alike.

double RootOfEllipse(double r0, double z0, double z1, double g)
{
  const double n0 = r0 * z0;
  double s0 = z1 - 1.0;
  double s1 = (g < 0.0 ? 0.0 : std::hypot(n0, z1) - 1.0);
  double s = 0.0;
  for (int i = 0; i < kMaxBisectionSteps * 6; ++i)
  {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1)
    {
      break;
    }
    const double ratio0 = n0 / (s + r0);
    const double ratio1 = z1 / (s + 1.0);
    g = Square(ratio0) + Square(ratio1) - 1.0;
    if (g > 0.0)
    {
      s0 = s;
    }
    else if (g < 0.0)
    {
      s1 = s;
    }
    else
    {
      break;
    }
  }
  return s;
}

double RootOfEllipsoid(double r0, double r1, double z0, double z1, double z2, double g)
{
  const double n0 = r0 * z0;
  const double n1 = r1 * z1;
  double s0 = z2 - 1.0;
  double s1 = (g < 0.0 ? 0.0 : std::sqrt(n0 * n0 + n1 * n1 + z2 * z2) - 1.0);
  double s = 0.0;
  for (int i = 0; i < kMaxBisectionSteps * 6; ++i)
  {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1)
    {
      break;
    }
    const double ratio0 = n0 / (s + r0);
    const double ratio1 = n1 / (s + r1);
    const double ratio2 = z2 / (s + 1.0);
    g = Square(ratio0) + Square(ratio1) + Square(ratio2) - 1.0;
    if (g > 0.0)
    {
      s0 = s;
    }
    else if (g < 0.0)
    {
      s1 = s;
    }
    else
    {
      break;
    }
  }
  return s;
}

// e0 >= e1 > 0, y0, y1 >= 0. Returns the distance and the closest point (x0, x1).
double DistanceEllipseSorted(double e0, double e1, double y0, double y1, double& x0, double& x1)
{
  if (y1 > 0.0)
  {
    if (y0 > 0.0)
    {
      const double z0 = y0 / e0;
      const double z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g != 0.0)
      {
        const double r0 = Square(e0 / e1);
        const double s = RootOfEllipse(r0, z0, z1, g);
        x0 = r0 * y0 / (s + r0);
        x1 = y1 / (s + 1.0);
        return std::hypot(x0 - y0, x1 - y1);
      }
      x0 = y0;
      x1 = y1;
      return 0.0;
    }
    x0 = 0.0;
    x1 = e1;
    return std::abs(y1 - e1);
  }
  const double numer0 = e0 * y0;
  const double denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0)
  {
    const double xde0 = numer0 / denom0;
    x0 = e0 * xde0;
    x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
    return std::hypot(x0 - y0, x1);
  }
  x0 = e0;
  x1 = 0.0;
  return std::abs(y0 - e0);
}

// e sorted e0 >= e1 >= e2 > 0, y >= 0 componentwise. Returns the distance and closest point x.
double DistanceEllipsoidSorted(const double e[3], const double y[3], double x[3])
{
  if (y[2] > 0.0)
  {
    if (y[1] > 0.0)
    {
      if (y[0] > 0.0)
      {
        const double z0 = y[0] / e[0];
        const double z1 = y[1] / e[1];
        const double z2 = y[2] / e[2];
        const double g = z0 * z0 + z1 * z1 + z2 * z2 - 1.0;
        if (g != 0.0)
        {
          const double r0 = Square(e[0] / e[2]);
          const double r1 = Square(e[1] / e[2]);
          const double s = RootOfEllipsoid(r0, r1, z0, z1, z2, g);
          x[0] = r0 * y[0] / (s + r0);
          x[1] = r1 * y[1] / (s + r1);
          x[2] = y[2] / (s + 1.0);
          return std::sqrt(Square(x[0] - y[0]) + Square(x[1] - y[1]) + Square(x[2] - y[2]));
        }
        x[0] = y[0];
        x[1] = y[1];
        x[2] = y[2];
        return 0.0;
      }
      x[0] = 0.0;
      return DistanceEllipseSorted(e[1], e[2], y[1], y[2], x[1], x[2]);
    }
    x[1] = 0.0;
    if (y[0] > 0.0)
    {
      return DistanceEllipseSorted(e[0], e[2], y[0], y[2], x[0], x[2]);
    }
    x[0] = 0.0;
    x[2] = e[2];
    return std::abs(y[2] - e[2]);
  }
  // y2 == 0: the closest point may leave the plane for points deep inside.
  const double denom0 = e[0] * e[0] - e[2] * e[2];
  const double denom1 = e[1] * e[1] - e[2] * e[2];
  const double numer0 = e[0] * y[0];
  const double numer1 = e[1] * y[1];
  if (numer0 < denom0 && numer1 < denom1)
  {
    const double xde0 = numer0 / denom0;
    const double xde1 = numer1 / denom1;
    const double discr = 1.0 - xde0 * xde0 - xde1 * xde1;
    if (discr > 0.0)
    {
      x[0] = e[0] * xde0;
      x[1] = e[1] * xde1;
      x[2] = e[2] * std::sqrt(discr);
      return std::sqrt(Square(x[0] - y[0]) + Square(x[1] - y[1]) + x[2] * x[2]);
    }
  }
  x[2] = 0.0;
  return DistanceEllipseSorted(e[0], e[1], y[0], y[1], x[0], x[1]);
}

// Closest boundary point of an axis-aligned ellipsoid (local coordinates) and the distance.
double EllipsoidClosestPoint(dvec3 radii, dvec3 q, dvec3& closest)
{
  // Sort the axes by decreasing radius and reflect the query into the first octant.
  int order[3] = { 0, 1, 2 };
  std::sort(order, order + 3, [&](int a, int b) { return radii[a] > radii[b]; });
  double e[3];
  double y[3];
  double x[3];
  for (int i = 0; i < 3; ++i)
  {
    e[i] = radii[order[i]];
    y[i] = std::abs(q[order[i]]);
  }
  const double distance = DistanceEllipsoidSorted(e, y, x);
  for (int i = 0; i < 3; ++i)
  {
    closest[order[i]] = std::copysign(x[i], q[order[i]]);
  }
  return distance;
}

bool EllipsoidContainsLocal(dvec3 radii, dvec3 q)
{
  const dvec3 u = q / radii;
  return glm::dot(u, u) < 1.0;
}

// ---- Helix ------------------------------------------------------------------------------------

struct HelixCurve
{
  double a;          // helix radius
  double b;          // pitch / (2 pi)
  double length;     // S = 2 pi turns (parameter range [0, S])
  double halfHeight; // b S / 2

  explicit HelixCurve(const Shape& s)
    : a(s.majorRadius)
    , b(s.pitch / (2.0 * kPi))
    , length(2.0 * kPi * s.turns)
    , halfHeight(0.5 * s.pitch * s.turns)
  {
  }

  dvec3 Point(double s) const { return { a * std::cos(s), a * std::sin(s), b * s - halfHeight }; }
};

// Parameter of the point of the helix curve closest to q (local coordinates), exact to double
// precision. f(s) = |q - c(s)|^2 = rho^2 + a^2 - 2 a rho cos(s - phi) + (z' - b s)^2, z' = q.z +
// halfHeight. Its derivative g = f'/2 = a rho sin(s - phi) + b^2 s - b z' is monotone between
// the zeros of g' = a rho cos(s - phi) + b^2, so the minima are found by bracketing on those
// pieces. Since f(s) >= (rho - a)^2 + (z' - b s)^2, only |s - z'/b| <= sqrt(best - (rho-a)^2)/b
// can beat the best candidate: about one turn around the point's height.
double HelixClosestParameter(const HelixCurve& h, dvec3 q)
{
  const double rho = std::hypot(q.x, q.y);
  const double phi = std::atan2(q.y, q.x);
  const double zp = q.z + h.halfHeight;
  const auto f = [&](double s)
  {
    const dvec3 d = q - h.Point(s);
    return glm::dot(d, d);
  };
  const auto g = [&](double s) { return h.a * rho * std::sin(s - phi) + h.b * (h.b * s - zp); };
  const auto gPrime = [&](double s) { return h.a * rho * std::cos(s - phi) + h.b * h.b; };

  double bestS = 0.0;
  double bestF = f(0.0);
  const auto consider = [&](double s)
  {
    const double value = f(s);
    if (value < bestF)
    {
      bestF = value;
      bestS = s;
    }
  };
  consider(h.length);
  // Upper bound: the curve points at the point's own azimuth nearest its height.
  const double s0 = zp / h.b;
  const double k0 = std::round((s0 - phi) / (2.0 * kPi));
  for (double k = k0 - 1.0; k <= k0 + 1.0; k += 1.0)
  {
    const double s = phi + 2.0 * kPi * k;
    if (s >= 0.0 && s <= h.length)
    {
      consider(s);
    }
  }
  const double slack = std::max(0.0, bestF - Square(rho - h.a));
  const double halfWindow = std::sqrt(slack) / h.b * (1.0 + 1e-12) + 1e-12;
  const double lo = std::max(0.0, s0 - halfWindow);
  const double hi = std::min(h.length, s0 + halfWindow);
  if (!(lo < hi))
  {
    return bestS;
  }

  // Split [lo, hi] where g' = 0, i.e. s - phi = +-acos(-b^2 / (a rho)) + 2 pi k.
  std::vector<double> cuts{ lo, hi };
  const double ar = h.a * rho;
  if (ar > h.b * h.b)
  {
    const double u = std::acos(-h.b * h.b / ar);
    for (const double base : { phi + u, phi - u })
    {
      double k = std::ceil((lo - base) / (2.0 * kPi));
      for (double s = base + 2.0 * kPi * k; s < hi; s = base + 2.0 * kPi * (k += 1.0))
      {
        if (s > lo)
        {
          cuts.push_back(s);
        }
      }
    }
  }
  std::sort(cuts.begin(), cuts.end());

  for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
  {
    double l = cuts[i];
    double u = cuts[i + 1];
    consider(l);
    consider(u);
    double gl = g(l);
    const double gu = g(u);
    if (!(gl < 0.0 && gu > 0.0))
    {
      continue; // no minimum of f inside this monotone piece
    }
    // Safeguarded Newton on the increasing piece.
    double s = 0.5 * (l + u);
    for (int it = 0; it < kMaxBisectionSteps; ++it)
    {
      const double gs = g(s);
      if (gs == 0.0)
      {
        break;
      }
      if (gs < 0.0)
      {
        l = s;
        gl = gs;
      }
      else
      {
        u = s;
      }
      const double slope = gPrime(s);
      double next = slope > 0.0 ? s - gs / slope : 0.5 * (l + u);
      if (!(next > l && next < u))
      {
        next = 0.5 * (l + u);
      }
      if (std::abs(next - s) <= 1e-15 * std::max(1.0, std::abs(s)) ||
        u - l <= 1e-15 * std::max(1.0, std::abs(s)))
      {
        s = next;
        break;
      }
      s = next;
    }
    consider(s);
  }
  return bestS;
}

double HelixSignedDistanceLocal(const Shape& shape, dvec3 q, dvec3* normalLocal)
{
  const HelixCurve h(shape);
  const double s = HelixClosestParameter(h, q);
  const dvec3 c = h.Point(s);
  const dvec3 d = q - c;
  const double len = glm::length(d);
  if (normalLocal)
  {
    // On the curve itself every direction across it is equally close: take the radial one.
    *normalLocal = len > 0.0 ? d / len : dvec3(std::cos(s), std::sin(s), 0.0);
  }
  return len - shape.minorRadius;
}

// Distance from q (local) to the shell {|rho - a| <= r, |z| <= halfHeight + r} that holds the
// tube: a lower bound of the distance to the tube for points outside the shell, else 0.
double HelixShellDistance(const Shape& shape, dvec3 q)
{
  const HelixCurve h(shape);
  const double rho = std::hypot(q.x, q.y);
  const double radial = std::abs(rho - h.a) - shape.minorRadius;
  const double axial = std::abs(q.z) - h.halfHeight - shape.minorRadius;
  return std::max(0.0, std::max(radial, axial));
}

// ---- Torus and box helpers --------------------------------------------------------------------

double TorusSignedDistanceLocal(const Shape& s, dvec3 q, dvec3* normalLocal)
{
  const double rho = std::hypot(q.x, q.y);
  const double wx = rho - s.majorRadius;
  const double wz = q.z;
  const double len = std::hypot(wx, wz);
  if (normalLocal)
  {
    // Radial direction; on the axis every azimuth is equally close: take +x.
    const double ex = rho > 0.0 ? q.x / rho : 1.0;
    const double ey = rho > 0.0 ? q.y / rho : 0.0;
    if (len > 0.0)
    {
      *normalLocal = dvec3(wx / len * ex, wx / len * ey, wz / len);
    }
    else
    {
      *normalLocal = dvec3(ex, ey, 0.0);
    }
  }
  return len - s.minorRadius;
}

double BoxSignedDistanceLocal(dvec3 halfSizes, dvec3 q, dvec3* normalLocal)
{
  const dvec3 d = glm::abs(q) - halfSizes;
  const dvec3 outside = glm::max(d, dvec3(0.0));
  const double outsideLength = glm::length(outside);
  const double inside = std::min(std::max(d.x, std::max(d.y, d.z)), 0.0);
  if (normalLocal)
  {
    const dvec3 sign(q.x < 0.0 ? -1.0 : 1.0, q.y < 0.0 ? -1.0 : 1.0, q.z < 0.0 ? -1.0 : 1.0);
    if (outsideLength > 0.0)
    {
      *normalLocal = sign * outside / outsideLength;
    }
    else
    {
      // Inside (or on a face): the face of the largest d is the closest.
      const int axis = (d.x >= d.y && d.x >= d.z) ? 0 : (d.y >= d.z ? 1 : 2);
      dvec3 n(0.0);
      n[axis] = sign[axis];
      *normalLocal = n;
    }
  }
  return outsideLength + inside;
}

// ---- Ray intervals ----------------------------------------------------------------------------

void ClipAndAppend(double t0, double t1, double tmin, double tmax, std::vector<Interval>& out)
{
  t0 = std::max(t0, tmin);
  t1 = std::min(t1, tmax);
  if (t1 > t0)
  {
    out.push_back({ t0, t1 });
  }
}

// Roots of A t^2 + 2 B t + C = 0 for the unit sphere in scaled coordinates o', d'
// (A = d'.d', B = o'.d', C = o'.o' - 1), with the discriminant formed as A - |o' x d'|^2 to
// avoid cancellation for distant origins, and the stable root pair q/A, C/q.
bool UnitSphereRoots(dvec3 o, dvec3 d, double& t0, double& t1)
{
  const double A = glm::dot(d, d);
  const double B = glm::dot(o, d);
  const double C = glm::dot(o, o) - 1.0;
  const dvec3 cr = glm::cross(o, d);
  const double disc = A - glm::dot(cr, cr);
  if (!(disc > 0.0) || !(A > 0.0))
  {
    return false; // miss or tangent (a tangent touch has zero length)
  }
  const double q = -(B + std::copysign(std::sqrt(disc), B));
  if (q == 0.0)
  {
    return false;
  }
  t0 = q / A;
  t1 = C / q;
  if (t0 > t1)
  {
    std::swap(t0, t1);
  }
  return true;
}

// Interval of t where the 2D point (ox + t dx, oy + t dy) is inside the circle of radius r.
bool CircleInterval(double ox, double oy, double dx, double dy, double r, double& t0, double& t1)
{
  if (dx == 0.0 && dy == 0.0)
  {
    // Parallel to the axis: inside for every t, or never.
    t0 = -kInf;
    t1 = kInf;
    return ox * ox + oy * oy < r * r;
  }
  return UnitSphereRoots(dvec3(ox / r, oy / r, 0.0), dvec3(dx / r, dy / r, 0.0), t0, t1);
}

bool SlabInterval(double o, double d, double half, double& t0, double& t1)
{
  if (d == 0.0)
  {
    t0 = -kInf;
    t1 = kInf;
    return std::abs(o) < half;
  }
  t0 = (-half - o) / d;
  t1 = (half - o) / d;
  if (t0 > t1)
  {
    std::swap(t0, t1);
  }
  return true;
}

// Marches the ray over [a, b] by sphere tracing on an exact signed distance (never stepping
// over a boundary since |sdf| is at most the distance to it) with a minimum step; a sign change
// is refined by bisection. Appends the intervals where sdf < 0.
template<typename SignedDistance>
void MarchIntervals(const SignedDistance& sdf,
  dvec3 o,
  dvec3 d,
  double a,
  double b,
  double minStep,
  double scale,
  std::vector<Interval>& out)
{
  if (!(b > a))
  {
    return;
  }
  double t = a;
  double dist = sdf(o + t * d);
  bool inside = dist < 0.0;
  double entry = a;
  for (int step = 0; step < kMaxMarchSteps && t < b; ++step)
  {
    const double tn = std::min(t + std::max(std::abs(dist), minStep), b);
    const double dn = sdf(o + tn * d);
    if ((dn < 0.0) == inside)
    {
      t = tn;
      dist = dn;
      continue;
    }
    // Bracket [lo, hi]: lo has the old state, hi the new one. Refine by false position with
    // the Illinois correction (superlinear), bisecting whenever two steps failed to halve the
    // bracket, until it is kRootRelativeTolerance small.
    double lo = t;
    double hi = tn;
    double dHi = dn;
    double fLo = dist;
    double fHi = dn;
    int lastMoved = 0; // -1: lo moved last, +1: hi moved last
    double widthTwoStepsAgo = hi - lo;
    bool bisectNext = false;
    for (int it = 0; it < kMaxBisectionSteps; ++it)
    {
      if (hi - lo <= kRootRelativeTolerance * std::max(scale, std::max(std::abs(lo), std::abs(hi))))
      {
        break;
      }
      double x = 0.5 * (lo + hi);
      if (!bisectNext && fHi != fLo)
      {
        const double secant = lo - fLo * (hi - lo) / (fHi - fLo);
        if (secant > lo && secant < hi)
        {
          x = secant;
        }
      }
      if (!(x > lo && x < hi))
      {
        break; // no double left between the ends
      }
      const double fx = sdf(o + x * d);
      if ((fx < 0.0) == inside)
      {
        lo = x;
        fLo = fx;
        if (lastMoved == -1)
        {
          fHi *= 0.5;
        }
        lastMoved = -1;
      }
      else
      {
        hi = x;
        fHi = fx;
        dHi = fx;
        if (lastMoved == +1)
        {
          fLo *= 0.5;
        }
        lastMoved = +1;
      }
      if (it % 2 == 1)
      {
        bisectNext = hi - lo > 0.5 * widthTwoStepsAgo;
        widthTwoStepsAgo = hi - lo;
      }
      else
      {
        bisectNext = false;
      }
    }
    const double root = 0.5 * (lo + hi);
    if (inside)
    {
      out.push_back({ entry, root });
    }
    else
    {
      entry = root;
    }
    inside = !inside;
    t = hi;
    dist = dHi;
  }
  if (inside)
  {
    out.push_back({ entry, b });
  }
}

void TorusIntervals(const Shape& s,
  dvec3 o,
  dvec3 d,
  double tmin,
  double tmax,
  std::vector<Interval>& out)
{
  // Bound the march by the torus's bounding sphere and slab, slightly enlarged.
  const double outer = (s.majorRadius + s.minorRadius) * (1.0 + 1e-9);
  double a0, a1, z0, z1;
  if (!UnitSphereRoots(o / outer, d / outer, a0, a1) ||
    !SlabInterval(o.z, d.z, s.minorRadius * (1.0 + 1e-9), z0, z1))
  {
    return;
  }
  const double a = std::max({ tmin, a0, z0 });
  const double b = std::min({ tmax, a1, z1 });
  const auto sdf = [&s](dvec3 q) { return TorusSignedDistanceLocal(s, q, nullptr); };
  MarchIntervals(
    sdf, o, d, a, b, kMinStepRelative * s.minorRadius, s.majorRadius + s.minorRadius, out);
}

void HelixIntervals(const Shape& s,
  dvec3 o,
  dvec3 d,
  double tmin,
  double tmax,
  std::vector<Interval>& out)
{
  // The tube lies in the shell a - r <= rho <= a + r, |z| <= halfHeight + r: march only there.
  const HelixCurve h(s);
  const double r = s.minorRadius;
  const double margin = 1e-9 * (h.a + r);
  double c0, c1, z0, z1;
  if (!CircleInterval(o.x, o.y, d.x, d.y, h.a + r + margin, c0, c1) ||
    !SlabInterval(o.z, d.z, h.halfHeight + r + margin, z0, z1))
  {
    return;
  }
  const double a = std::max({ tmin, c0, z0 });
  const double b = std::min({ tmax, c1, z1 });
  if (!(b > a))
  {
    return;
  }
  std::vector<Interval> pieces{ { a, b } };
  double i0, i1;
  const double inner = h.a - r - margin;
  if (inner > 0.0 && CircleInterval(o.x, o.y, d.x, d.y, inner, i0, i1) && i1 > a && i0 < b)
  {
    pieces.clear();
    if (i0 > a)
    {
      pieces.push_back({ a, i0 });
    }
    if (i1 < b)
    {
      pieces.push_back({ i1, b });
    }
  }
  const auto sdf = [&s](dvec3 q) { return HelixSignedDistanceLocal(s, q, nullptr); };
  for (const Interval& piece : pieces)
  {
    MarchIntervals(sdf, o, d, piece.t0, piece.t1, kMinStepRelative * r, h.a + r, out);
  }
}

// ---- Threads ----------------------------------------------------------------------------------

// Runs body(i) for i in [0, count) on `threads` threads (the caller only waits, reports
// progress and polls abort, so the callbacks stay on the caller's thread). Returns false if
// aborted. Each i writes disjoint output, so results do not depend on the schedule.
bool ParallelFor(int count,
  int threads,
  const std::function<void(int)>& body,
  const VoxelizeOptions& options,
  double progressBase,
  double progressWeight)
{
  const auto report = [&](int done)
  {
    if (options.progress)
    {
      options.progress(progressBase + progressWeight * done / std::max(1, count));
    }
  };
  const auto aborted = [&]() { return options.abort && options.abort(); };
  threads = std::max(1, std::min(threads, count));
  if (aborted())
  {
    return false;
  }
  if (threads == 1)
  {
    for (int i = 0; i < count; ++i)
    {
      if (aborted())
      {
        return false;
      }
      body(i);
      report(i + 1);
    }
    return true;
  }

  std::atomic<int> next{ 0 };
  std::atomic<bool> stop{ false };
  int done = 0;
  std::mutex mutex;
  std::condition_variable finished;
  const auto worker = [&]()
  {
    for (;;)
    {
      const int i = next.fetch_add(1);
      if (i >= count || stop.load())
      {
        return;
      }
      body(i);
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
      }
      finished.notify_one();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (int t = 0; t < threads; ++t)
  {
    pool.emplace_back(worker);
  }
  // Wake on every finished slab (or every 20 ms to poll abort); the callbacks run unlocked.
  int reported = 0;
  for (;;)
  {
    int now;
    {
      std::unique_lock<std::mutex> lock(mutex);
      finished.wait_for(
        lock, std::chrono::milliseconds(20), [&]() { return done != reported || done >= count; });
      now = done;
    }
    if (now != reported)
    {
      reported = now;
      report(now);
    }
    if (now >= count)
    {
      break;
    }
    if (aborted())
    {
      stop.store(true);
      break;
    }
  }
  for (std::thread& t : pool)
  {
    t.join();
  }
  return !stop.load();
}

int ThreadCount(const VoxelizeOptions& options)
{
  if (options.threads > 0)
  {
    return options.threads;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

// ---- Noise ------------------------------------------------------------------------------------

std::uint64_t SplitMix64(std::uint64_t x)
{
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

} // namespace

// ---- Shapes -------------------------------------------------------------------------------------

Shape MakeSphere(int label, double level, dvec3 center, double radius)
{
  Shape s;
  s.kind = ShapeKind::Sphere;
  s.label = label;
  s.level = level;
  s.center = center;
  s.radii = dvec3(radius);
  return s;
}

Shape MakeEllipsoid(int label, double level, dvec3 center, dvec3 radii, const dmat3& rotation)
{
  Shape s;
  s.kind = ShapeKind::Ellipsoid;
  s.label = label;
  s.level = level;
  s.center = center;
  s.radii = radii;
  s.rotation = rotation;
  return s;
}

Shape MakeBox(int label, double level, dvec3 center, dvec3 halfSizes, const dmat3& rotation)
{
  Shape s = MakeEllipsoid(label, level, center, halfSizes, rotation);
  s.kind = ShapeKind::Box;
  return s;
}

Shape MakeHalfSpace(int label, double level, dvec3 pointOnPlane, dvec3 outwardNormal)
{
  Shape s;
  s.kind = ShapeKind::HalfSpace;
  s.label = label;
  s.level = level;
  s.center = pointOnPlane;
  s.rotation = FrameFromAxis(outwardNormal);
  if (glm::length(outwardNormal) == 0.0 || !Finite(outwardNormal))
  {
    s.radii = dvec3(-1.0); // marks the invalid normal for Validate()
  }
  return s;
}

Shape MakeTorus(int label,
  double level,
  dvec3 center,
  dvec3 axis,
  double majorRadius,
  double minorRadius)
{
  Shape s;
  s.kind = ShapeKind::Torus;
  s.label = label;
  s.level = level;
  s.center = center;
  s.rotation = FrameFromAxis(axis);
  s.majorRadius = majorRadius;
  s.minorRadius = minorRadius;
  if (glm::length(axis) == 0.0 || !Finite(axis))
  {
    s.radii = dvec3(-1.0);
  }
  return s;
}

Shape MakeHelixTube(int label,
  double level,
  dvec3 center,
  dvec3 axis,
  double helixRadius,
  double pitch,
  double turns,
  double tubeRadius)
{
  Shape s = MakeTorus(label, level, center, axis, helixRadius, tubeRadius);
  s.kind = ShapeKind::HelixTube;
  s.pitch = pitch;
  s.turns = turns;
  return s;
}

Shape MakeManualHelix(int label,
  double level,
  dvec3 center,
  dvec3 axis,
  double helixRadius,
  double pitch,
  double turns,
  double tubeRadius)
{
  Shape s = MakeHelixTube(label, level, center, axis, helixRadius, pitch, turns, tubeRadius);
  s.kind = ShapeKind::ManualHelix;
  return s;
}

dmat3 RotationXYZDegrees(dvec3 anglesDegrees)
{
  const dvec3 a = anglesDegrees * (kPi / 180.0);
  const double cx = std::cos(a.x), sx = std::sin(a.x);
  const double cy = std::cos(a.y), sy = std::sin(a.y);
  const double cz = std::cos(a.z), sz = std::sin(a.z);
  // glm matrices are column-major: dmat3(col0, col1, col2).
  const dmat3 rx(dvec3(1, 0, 0), dvec3(0, cx, sx), dvec3(0, -sx, cx));
  const dmat3 ry(dvec3(cy, 0, -sy), dvec3(0, 1, 0), dvec3(sy, 0, cy));
  const dmat3 rz(dvec3(cz, sz, 0), dvec3(-sz, cz, 0), dvec3(0, 0, 1));
  return rz * ry * rx;
}

dmat3 FrameFromAxis(dvec3 axis)
{
  const double len = glm::length(axis);
  if (!(len > 0.0) || !Finite(axis))
  {
    return dmat3(1.0);
  }
  const dvec3 z = axis / len;
  // Project the world axis least aligned with z (x first, so that +z gives the identity).
  const dvec3 helper = std::abs(z.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  const dvec3 x = glm::normalize(helper - glm::dot(helper, z) * z);
  const dvec3 y = glm::cross(z, x);
  return dmat3(x, y, z);
}

std::string Validate(const Shape& s)
{
  std::ostringstream msg;
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!Finite(s.center) || !std::isfinite(s.level))
  {
    return "centre and level must be finite";
  }
  if (s.label < 0)
  {
    msg << "label must be >= 0, got " << s.label;
    return msg.str();
  }
  switch (s.kind)
  {
    case ShapeKind::Sphere:
      if (!positive(s.radii.x))
      {
        msg << "sphere radius must be > 0, got " << s.radii.x;
      }
      break;
    case ShapeKind::Ellipsoid:
    case ShapeKind::Box:
      if (!positive(s.radii.x) || !positive(s.radii.y) || !positive(s.radii.z))
      {
        msg << (s.kind == ShapeKind::Box ? "box half sizes" : "ellipsoid radii")
            << " must be > 0, got (" << s.radii.x << ", " << s.radii.y << ", " << s.radii.z << ")";
      }
      break;
    case ShapeKind::HalfSpace:
      if (s.radii.x < 0.0)
      {
        msg << "half-space normal must be a non-zero finite vector";
      }
      break;
    case ShapeKind::Torus:
      if (s.radii.x < 0.0)
      {
        msg << "torus axis must be a non-zero finite vector";
      }
      else if (!positive(s.majorRadius) || !positive(s.minorRadius))
      {
        msg << "torus radii must be > 0, got R = " << s.majorRadius << ", r = " << s.minorRadius;
      }
      break;
    case ShapeKind::HelixTube:
    case ShapeKind::ManualHelix:
      if (s.radii.x < 0.0)
      {
        msg << "helix axis must be a non-zero finite vector";
      }
      else if (!positive(s.majorRadius) || !positive(s.minorRadius))
      {
        msg << "helix radius and tube radius must be > 0, got " << s.majorRadius << " and "
            << s.minorRadius;
      }
      else if (!positive(s.pitch) || !positive(s.turns))
      {
        msg << "helix pitch and turns must be > 0, got " << s.pitch << " and " << s.turns;
      }
      break;
  }
  if (msg.str().empty())
  {
    // Sizes and positions whose squares and products are finite and normal.
    const auto length = [](double v) { return v >= kMinLength && v <= kMaxLength; };
    const bool centreOk = std::abs(s.center.x) <= kMaxLength && std::abs(s.center.y) <= kMaxLength &&
      std::abs(s.center.z) <= kMaxLength;
    bool sizesOk = true;
    switch (s.kind)
    {
      case ShapeKind::Sphere:
        sizesOk = length(s.radii.x);
        break;
      case ShapeKind::Ellipsoid:
      case ShapeKind::Box:
        sizesOk = length(s.radii.x) && length(s.radii.y) && length(s.radii.z);
        break;
      case ShapeKind::HalfSpace:
        break;
      case ShapeKind::Torus:
        sizesOk = length(s.majorRadius) && length(s.minorRadius);
        break;
      case ShapeKind::HelixTube:
      case ShapeKind::ManualHelix:
        sizesOk = length(s.majorRadius) && length(s.minorRadius) && length(s.pitch) &&
          length(s.pitch * s.turns);
        break;
    }
    if (!centreOk)
    {
      msg << "centre coordinates must be within +-" << kMaxLength << ", got (" << s.center.x
          << ", " << s.center.y << ", " << s.center.z << ")";
    }
    else if (!sizesOk)
    {
      msg << "shape sizes (radii, half sizes, pitch, helix height) must be " << kMinLength
          << " to " << kMaxLength << " (their squares must be finite and not vanish)";
    }
  }
  if (s.kind != ShapeKind::HalfSpace && s.kind != ShapeKind::Sphere)
  {
    // The frame must be a rotation (the factories make it one).
    const dmat3 e = glm::transpose(s.rotation) * s.rotation - dmat3(1.0);
    double worst = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      for (int r = 0; r < 3; ++r)
      {
        worst = std::max(worst, std::abs(e[c][r]));
      }
    }
    if (msg.str().empty() && !(worst < 1e-9 && glm::determinant(s.rotation) > 0.0))
    {
      msg << "shape rotation must be orthonormal with determinant +1";
    }
  }
  return msg.str();
}

double ShapeSignedDistance(const Shape& s, dvec3 p)
{
  const dvec3 q = ToLocal(s, p);
  switch (s.kind)
  {
    case ShapeKind::Sphere:
      return glm::length(p - s.center) - s.radii.x;
    case ShapeKind::Ellipsoid:
    {
      dvec3 closest;
      const double distance = EllipsoidClosestPoint(s.radii, q, closest);
      return EllipsoidContainsLocal(s.radii, q) ? -distance : distance;
    }
    case ShapeKind::Box:
      return BoxSignedDistanceLocal(s.radii, q, nullptr);
    case ShapeKind::HalfSpace:
      return q.z;
    case ShapeKind::Torus:
      return TorusSignedDistanceLocal(s, q, nullptr);
    case ShapeKind::HelixTube:
    case ShapeKind::ManualHelix:
      return HelixSignedDistanceLocal(s, q, nullptr);
  }
  return kInf;
}

dvec3 ShapeNormal(const Shape& s, dvec3 p)
{
  const dvec3 q = ToLocal(s, p);
  dvec3 n(0.0, 0.0, 1.0);
  switch (s.kind)
  {
    case ShapeKind::Sphere:
    {
      const dvec3 d = p - s.center;
      const double len = glm::length(d);
      return len > 0.0 ? d / len : dvec3(0.0, 0.0, 1.0);
    }
    case ShapeKind::Ellipsoid:
    {
      dvec3 closest;
      EllipsoidClosestPoint(s.radii, q, closest);
      // The gradient of the implicit function at the closest point is normal there.
      n = glm::normalize(closest / (s.radii * s.radii));
      break;
    }
    case ShapeKind::Box:
      BoxSignedDistanceLocal(s.radii, q, &n);
      break;
    case ShapeKind::HalfSpace:
      n = dvec3(0.0, 0.0, 1.0);
      break;
    case ShapeKind::Torus:
      TorusSignedDistanceLocal(s, q, &n);
      break;
    case ShapeKind::HelixTube:
    case ShapeKind::ManualHelix:
      HelixSignedDistanceLocal(s, q, &n);
      break;
  }
  return s.rotation * n;
}

bool ShapeContains(const Shape& s, dvec3 p)
{
  switch (s.kind)
  {
    case ShapeKind::Sphere:
    {
      const dvec3 d = p - s.center;
      return glm::dot(d, d) < s.radii.x * s.radii.x;
    }
    case ShapeKind::Ellipsoid:
      return EllipsoidContainsLocal(s.radii, ToLocal(s, p));
    case ShapeKind::Box:
    {
      const dvec3 q = glm::abs(ToLocal(s, p));
      return q.x < s.radii.x && q.y < s.radii.y && q.z < s.radii.z;
    }
    case ShapeKind::HalfSpace:
      return glm::dot(p - s.center, s.rotation[2]) < 0.0;
    case ShapeKind::Torus:
    {
      const dvec3 q = ToLocal(s, p);
      return Square(std::hypot(q.x, q.y) - s.majorRadius) + q.z * q.z <
        s.minorRadius * s.minorRadius;
    }
    case ShapeKind::HelixTube:
    case ShapeKind::ManualHelix:
    {
      const dvec3 q = ToLocal(s, p);
      return HelixShellDistance(s, q) <= 0.0 && HelixSignedDistanceLocal(s, q, nullptr) < 0.0;
    }
  }
  return false;
}

double ShapeDistanceLowerBound(const Shape& s, dvec3 p)
{
  switch (s.kind)
  {
    case ShapeKind::Ellipsoid:
    {
      // The map q -> q / radii shrinks lengths by at most 1 / min radius, and takes the surface
      // to the unit sphere: distance >= min radius * | |q / radii| - 1 |.
      const dvec3 u = ToLocal(s, p) / s.radii;
      const double minRadius = std::min(s.radii.x, std::min(s.radii.y, s.radii.z));
      return minRadius * std::abs(glm::length(u) - 1.0);
    }
    case ShapeKind::HelixTube:
    case ShapeKind::ManualHelix:
    {
      const dvec3 q = ToLocal(s, p);
      const double shell = HelixShellDistance(s, q);
      return shell > 0.0 ? shell : std::abs(HelixSignedDistanceLocal(s, q, nullptr));
    }
    default:
      return std::abs(ShapeSignedDistance(s, p));
  }
}

std::vector<Interval> ShapeRayIntervals(const Shape& s,
  dvec3 origin,
  dvec3 dir,
  double tmin,
  double tmax)
{
  std::vector<Interval> out;
  if (!(tmax > tmin))
  {
    return out;
  }
  const dvec3 o = ToLocal(s, origin);
  const dvec3 d = ToLocalDirection(s, dir);
  double t0, t1;
  switch (s.kind)
  {
    case ShapeKind::Sphere:
    case ShapeKind::Ellipsoid:
      if (UnitSphereRoots(o / s.radii, d / s.radii, t0, t1))
      {
        ClipAndAppend(t0, t1, tmin, tmax, out);
      }
      break;
    case ShapeKind::Box:
    {
      double lo = -kInf;
      double hi = kInf;
      for (int i = 0; i < 3; ++i)
      {
        if (!SlabInterval(o[i], d[i], s.radii[i], t0, t1))
        {
          return out;
        }
        lo = std::max(lo, t0);
        hi = std::min(hi, t1);
      }
      ClipAndAppend(lo, hi, tmin, tmax, out);
      break;
    }
    case ShapeKind::HalfSpace:
      // Inside where o.z + t d.z < 0.
      if (d.z == 0.0)
      {
        if (o.z < 0.0)
        {
          ClipAndAppend(tmin, tmax, tmin, tmax, out);
        }
      }
      else if (d.z > 0.0)
      {
        ClipAndAppend(-kInf, -o.z / d.z, tmin, tmax, out);
      }
      else
      {
        ClipAndAppend(-o.z / d.z, kInf, tmin, tmax, out);
      }
      break;
    case ShapeKind::Torus:
      TorusIntervals(s, o, d, tmin, tmax, out);
      break;
    case ShapeKind::HelixTube:
    case ShapeKind::ManualHelix:
      HelixIntervals(s, o, d, tmin, tmax, out);
      break;
  }
  return out;
}

// ---- Scene --------------------------------------------------------------------------------------

std::string Scene::Validate() const
{
  for (std::size_t k = 0; k < this->Shapes_.size(); ++k)
  {
    const std::string problem = phantom::Validate(this->Shapes_[k]);
    if (!problem.empty())
    {
      return "shape " + std::to_string(k) + ": " + problem;
    }
  }
  if (!std::isfinite(this->BackgroundLevel_))
  {
    return "background level must be finite";
  }
  return std::string();
}

int Scene::ShapeAt(dvec3 p) const
{
  for (int k = static_cast<int>(this->Shapes_.size()) - 1; k >= 0; --k)
  {
    if (ShapeContains(this->Shapes_[k], p))
    {
      return k;
    }
  }
  return -1;
}

int Scene::LabelAt(dvec3 p) const
{
  const int k = this->ShapeAt(p);
  return k < 0 ? 0 : this->Shapes_[k].label;
}

double Scene::LevelAt(dvec3 p) const
{
  const int k = this->ShapeAt(p);
  return k < 0 ? this->BackgroundLevel_ : this->Shapes_[k].level;
}

namespace
{
// The composed signed distance of a label's region, with the shape whose surface is the active
// one and the sign its normal takes (+1: outward of that shape, -1: inward).
struct ComposedDistance
{
  double distance = kInf;
  int shape = -1;
  double sign = 1.0;
};

ComposedDistance ComposeRegionDistance(const std::vector<Shape>& shapes, dvec3 p, int label)
{
  const int n = static_cast<int>(shapes.size());
  std::vector<double> d(n);
  for (int k = 0; k < n; ++k)
  {
    d[k] = ShapeSignedDistance(shapes[k], p);
  }
  ComposedDistance best;
  if (label == 0 && n > 0)
  {
    // Complement of the union of all shapes: -min_k d_k.
    int argmin = 0;
    for (int k = 1; k < n; ++k)
    {
      if (d[k] < d[argmin])
      {
        argmin = k;
      }
    }
    best = { -d[argmin], argmin, -1.0 };
  }
  else if (label == 0)
  {
    best = { -kInf, -1, 1.0 }; // no shapes: background everywhere
  }
  for (int k = 0; k < n; ++k)
  {
    if (shapes[k].label != label)
    {
      continue;
    }
    // Shape k minus every later shape of another label: max(d_k, -d_j).
    ComposedDistance term{ d[k], k, 1.0 };
    for (int j = k + 1; j < n; ++j)
    {
      if (shapes[j].label != label && -d[j] > term.distance)
      {
        term = { -d[j], j, -1.0 };
      }
    }
    if (term.distance < best.distance)
    {
      best = term;
    }
  }
  return best;
}

double MidPoint(double a, double b)
{
  return std::isfinite(b) ? 0.5 * (a + b) : a + std::max(1.0, std::abs(a));
}
} // namespace

double Scene::SignedDistance(dvec3 p, int label) const
{
  return ComposeRegionDistance(this->Shapes_, p, label).distance;
}

dvec3 Scene::Normal(dvec3 p, int label) const
{
  const ComposedDistance c = ComposeRegionDistance(this->Shapes_, p, label);
  if (c.shape < 0)
  {
    return dvec3(0.0);
  }
  return c.sign * ShapeNormal(this->Shapes_[c.shape], p);
}

std::vector<RaySegment> Scene::Segments(dvec3 origin, dvec3 dir, double tmin, double tmax) const
{
  std::vector<RaySegment> segments;
  if (!std::isfinite(tmin) || !(tmax > tmin) || !Finite(origin) || !Finite(dir))
  {
    return segments;
  }
  const int n = static_cast<int>(this->Shapes_.size());
  std::vector<std::vector<Interval>> inside(n);
  std::vector<double> cuts{ tmin, tmax };
  for (int k = 0; k < n; ++k)
  {
    inside[k] = ShapeRayIntervals(this->Shapes_[k], origin, dir, tmin, tmax);
    for (const Interval& i : inside[k])
    {
      cuts.push_back(i.t0);
      cuts.push_back(i.t1);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  // Between consecutive cuts every shape is wholly in or out; the last one in wins.
  const auto covers = [](const std::vector<Interval>& intervals, double t)
  {
    for (const Interval& i : intervals)
    {
      if (t > i.t0 && t < i.t1)
      {
        return true;
      }
    }
    return false;
  };
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c)
  {
    const double mid = MidPoint(cuts[c], cuts[c + 1]);
    int top = -1;
    for (int k = n - 1; k >= 0; --k)
    {
      if (covers(inside[k], mid))
      {
        top = k;
        break;
      }
    }
    const int label = top < 0 ? 0 : this->Shapes_[top].label;
    if (!segments.empty() && segments.back().label == label)
    {
      segments.back().t1 = cuts[c + 1];
    }
    else
    {
      segments.push_back({ cuts[c], cuts[c + 1], label, top });
    }
  }
  return segments;
}

bool Scene::FirstHit(dvec3 origin,
  dvec3 dir,
  double tmin,
  double tmax,
  const std::function<bool(int)>& visible,
  Hit& out) const
{
  const std::vector<RaySegment> segments = this->Segments(origin, dir, tmin, tmax);
  for (std::size_t i = 0; i < segments.size(); ++i)
  {
    const RaySegment& s = segments[i];
    if (!visible(s.label))
    {
      continue;
    }
    out.t = s.t0;
    out.label = s.label;
    out.shape = s.shape;
    out.point = origin + s.t0 * dir;
    out.normal = this->Normal(out.point, s.label);
    out.startedInside = (i == 0);
    return true;
  }
  return false;
}

bool Scene::FirstHit(dvec3 origin, dvec3 dir, double tmin, double tmax, Hit& out) const
{
  return this->FirstHit(
    origin, dir, tmin, tmax, [](int label) { return label != 0; }, out);
}

// ---- Grid ---------------------------------------------------------------------------------------

dvec3 Grid::PhysicalToIndex(dvec3 p) const
{
  return (glm::inverse(this->direction) * (p - this->origin)) / this->spacing;
}

std::array<int, 6> Grid::WholeExtent() const
{
  return { { 0, this->dims[0] - 1, 0, this->dims[1] - 1, 0, this->dims[2] - 1 } };
}

double Grid::VoxelVolume() const
{
  return std::abs(glm::determinant(this->direction)) * this->spacing.x * this->spacing.y *
    this->spacing.z;
}

std::string Grid::Validate() const
{
  std::ostringstream msg;
  if (this->dims[0] < 1 || this->dims[1] < 1 || this->dims[2] < 1)
  {
    msg << "dimensions must be >= 1, got (" << this->dims[0] << ", " << this->dims[1] << ", "
        << this->dims[2] << ")";
  }
  else if (!(this->spacing.x > 0.0 && this->spacing.y > 0.0 && this->spacing.z > 0.0) ||
    !Finite(this->spacing))
  {
    msg << "spacing must be > 0, got (" << this->spacing.x << ", " << this->spacing.y << ", "
        << this->spacing.z << ")";
  }
  else if (!Finite(this->origin))
  {
    msg << "origin must be finite";
  }
  else if (!(std::abs(this->origin.x) <= kMaxLength && std::abs(this->origin.y) <= kMaxLength &&
             std::abs(this->origin.z) <= kMaxLength))
  {
    msg << "origin must be within +-" << kMaxLength << ", got (" << this->origin.x << ", "
        << this->origin.y << ", " << this->origin.z << ")";
  }
  else if (!Finite(this->direction[0]) || !Finite(this->direction[1]) ||
    !Finite(this->direction[2]))
  {
    msg << "direction matrix must be finite";
  }
  else
  {
    // Singular if the determinant is negligible against the column lengths.
    const double scale = glm::length(this->direction[0]) * glm::length(this->direction[1]) *
      glm::length(this->direction[2]);
    const double det = glm::determinant(this->direction);
    if (!std::isfinite(det) || !(std::abs(det) > 1e-12 * scale) || !(scale > 0.0))
    {
      msg << "direction matrix must be non-singular (determinant " << det << ")";
      return msg.str();
    }
    // The voxel's edges (spacing times the direction's column lengths) within the bounds of a
    // length: a spacing of 1e300 or 1e-300 overflowed or flushed every distance to zero.
    for (int a = 0; a < 3; ++a)
    {
      const double edge = this->spacing[a] * glm::length(this->direction[a]);
      if (!(edge >= kMinLength && edge <= kMaxLength))
      {
        msg << "spacing must be " << kMinLength << " to " << kMaxLength
            << " (times the length of the direction matrix's column), got (" << this->spacing.x
            << ", " << this->spacing.y << ", " << this->spacing.z << ")";
        break;
      }
    }
  }
  return msg.str();
}

std::size_t ExtentSize(const Extent& e)
{
  if (e[1] < e[0] || e[3] < e[2] || e[5] < e[4])
  {
    return 0;
  }
  return static_cast<std::size_t>(e[1] - e[0] + 1) * static_cast<std::size_t>(e[3] - e[2] + 1) *
    static_cast<std::size_t>(e[5] - e[4] + 1);
}

// ---- Scalars ------------------------------------------------------------------------------------

std::size_t ScalarSize(ScalarType type)
{
  switch (type)
  {
    case ScalarType::UInt8:
      return 1;
    case ScalarType::UInt16:
    case ScalarType::Int16:
      return 2;
    case ScalarType::Float32:
      return 4;
    case ScalarType::Float64:
      return 8;
  }
  return 0;
}

const char* ScalarTypeName(ScalarType type)
{
  switch (type)
  {
    case ScalarType::UInt8:
      return "uint8";
    case ScalarType::UInt16:
      return "uint16";
    case ScalarType::Int16:
      return "int16";
    case ScalarType::Float32:
      return "float32";
    case ScalarType::Float64:
      return "float64";
  }
  return "unknown";
}

template<typename T>
T ConvertScalar(double value)
{
  if constexpr (std::is_integral<T>::value)
  {
    if (std::isnan(value))
    {
      return T(0);
    }
    const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    return static_cast<T>(std::min(hi, std::max(lo, std::round(value))));
  }
  else
  {
    // Out-of-range finite doubles would be undefined for float: clamp them.
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    if (std::isfinite(value))
    {
      value = std::min(hi, std::max(-hi, value));
    }
    return static_cast<T>(value);
  }
}

template std::uint8_t ConvertScalar<std::uint8_t>(double);
template std::uint16_t ConvertScalar<std::uint16_t>(double);
template std::int16_t ConvertScalar<std::int16_t>(double);
template float ConvertScalar<float>(double);
template double ConvertScalar<double>(double);

void StoreScalar(double value, ScalarType type, void* buffer, std::size_t index)
{
  switch (type)
  {
    case ScalarType::UInt8:
      static_cast<std::uint8_t*>(buffer)[index] = ConvertScalar<std::uint8_t>(value);
      break;
    case ScalarType::UInt16:
      static_cast<std::uint16_t*>(buffer)[index] = ConvertScalar<std::uint16_t>(value);
      break;
    case ScalarType::Int16:
      static_cast<std::int16_t*>(buffer)[index] = ConvertScalar<std::int16_t>(value);
      break;
    case ScalarType::Float32:
      static_cast<float*>(buffer)[index] = ConvertScalar<float>(value);
      break;
    case ScalarType::Float64:
      static_cast<double*>(buffer)[index] = value;
      break;
  }
}

double LoadScalar(ScalarType type, const void* buffer, std::size_t index)
{
  switch (type)
  {
    case ScalarType::UInt8:
      return static_cast<const std::uint8_t*>(buffer)[index];
    case ScalarType::UInt16:
      return static_cast<const std::uint16_t*>(buffer)[index];
    case ScalarType::Int16:
      return static_cast<const std::int16_t*>(buffer)[index];
    case ScalarType::Float32:
      return static_cast<const float*>(buffer)[index];
    case ScalarType::Float64:
      return static_cast<const double*>(buffer)[index];
  }
  return 0.0;
}

void ConvertBuffer(const double* values, std::size_t count, ScalarType type, void* out)
{
  for (std::size_t i = 0; i < count; ++i)
  {
    StoreScalar(values[i], type, out, i);
  }
}

std::uint64_t NoiseKey(std::uint64_t seed)
{
  std::mt19937_64 engine(seed);
  return engine();
}

double GaussianNoise(std::uint64_t key, std::uint64_t index)
{
  // Two independent 53-bit uniforms from a counter-based hash, then Box-Muller.
  const std::uint64_t h1 = SplitMix64(key ^ SplitMix64(index));
  const std::uint64_t h2 = SplitMix64(h1 ^ 0xD1B54A32D192ED03ull);
  const double u1 = (static_cast<double>(h1 >> 11) + 0.5) * 0x1.0p-53; // (0, 1)
  const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;         // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// ---- Manual helix path --------------------------------------------------------------------------

std::vector<std::array<int, 3>> ManualHelixVoxels(const Shape& shape,
  const Grid& grid,
  std::string* error)
{
  using Voxel = std::array<int, 3>;
  std::vector<Voxel> walk;
  if (error)
  {
    error->clear();
  }
  if (!IsHelix(shape) || !phantom::Validate(shape).empty() || !grid.Validate().empty())
  {
    if (error)
    {
      *error = "not a valid helix on a valid grid";
    }
    return walk;
  }
  // Walk the centre curve in steps of at most 0.2 voxel in index space (the Frobenius norm
  // bounds how much index space a unit of physical length covers), rounding to the nearest
  // voxel: consecutive distinct voxels then differ by at most 1 per axis (26-neighbours).
  const HelixCurve h(shape);
  const dmat3 physicalToIndex = glm::inverse(grid.direction *
    dmat3(dvec3(grid.spacing.x, 0, 0), dvec3(0, grid.spacing.y, 0), dvec3(0, 0, grid.spacing.z)));
  double norm = 0.0;
  for (int c = 0; c < 3; ++c)
  {
    norm += glm::dot(physicalToIndex[c], physicalToIndex[c]);
  }
  norm = std::sqrt(norm);
  const double speed = std::hypot(h.a, h.b); // physical length per unit of s

  // Only the part of the curve in the grid's slab along the helix axis can reach a voxel of the
  // grid: the local z of the grid's box, widened by two voxels, bounds s (z = b s - halfHeight).
  // A helix of a million turns on a small grid walks a few turns, not the million.
  double zLow = kInf, zHigh = -kInf;
  const std::array<int, 6> whole = grid.WholeExtent();
  for (int corner = 0; corner < 8; ++corner)
  {
    const dvec3 ijk((corner & 1) ? whole[1] + 2.0 : whole[0] - 2.0,
      (corner & 2) ? whole[3] + 2.0 : whole[2] - 2.0, (corner & 4) ? whole[5] + 2.0 : whole[4] - 2.0);
    const double z = ToLocal(shape, grid.IndexToPhysical(ijk)).z;
    zLow = std::min(zLow, z);
    zHigh = std::max(zHigh, z);
  }
  const double s0 = std::max(0.0, (zLow + h.halfHeight) / h.b);
  const double s1 = std::min(h.length, (zHigh + h.halfHeight) / h.b);
  if (!(s0 <= s1))
  {
    return walk; // the curve passes above or below the grid
  }
  // Bounded work: the part walked may be at most kMaxManualHelixLength voxels long.
  const double indexLength = (s1 - s0) * speed * norm;
  if (!(indexLength <= kMaxManualHelixLength))
  {
    if (error)
    {
      std::ostringstream msg;
      msg << "the manual helix's centre curve runs " << indexLength
          << " voxels within the grid's slab along its axis (at most " << kMaxManualHelixLength
          << "): fewer turns in the grid, a smaller helix radius or a larger pitch";
      *error = msg.str();
    }
    return walk;
  }
  const double ds = 0.2 / (speed * norm);
  const long steps = std::max(1L, static_cast<long>(std::ceil((s1 - s0) / ds)));
  const auto nearest = [](double x)
  {
    // Clamped far off the grid: no int overflow, and consecutive voxels stay neighbours.
    return static_cast<int>(std::floor(std::min(kMaxWalkIndex, std::max(-kMaxWalkIndex, x)) + 0.5));
  };
  for (long i = 0; i <= steps; ++i)
  {
    const double s =
      i == steps ? s1 : s0 + (s1 - s0) * static_cast<double>(i) / static_cast<double>(steps);
    const dvec3 world = shape.center + shape.rotation * h.Point(s);
    const dvec3 ijk = physicalToIndex * (world - grid.origin);
    const Voxel v{ { nearest(ijk.x), nearest(ijk.y), nearest(ijk.z) } };
    if (walk.empty() || walk.back() != v)
    {
      walk.push_back(v);
    }
  }

  // Thin: from each kept voxel jump to the *last* position of the walk that is a 26-neighbour
  // of it (or itself). Then no later kept voxel can be a neighbour of an earlier non-consecutive
  // one, so the path is one voxel thin; consecutive kept voxels are neighbours by construction.
  // The key packs 21 bits per axis relative to the walk's box: the walk spans at most
  // kMaxManualHelixLength voxels (< 2^21 - 2) per axis, so distinct voxels and their
  // neighbours never share a key (a fixed offset of 2^20 aliased the voxels of a long helix).
  Voxel low = walk.front();
  for (const Voxel& v : walk)
  {
    for (int a = 0; a < 3; ++a)
    {
      low[a] = std::min(low[a], v[a]);
    }
  }
  const auto key = [&low](const Voxel& v)
  {
    return (static_cast<std::int64_t>(v[0] + 1 - low[0]) << 42) |
      (static_cast<std::int64_t>(v[1] + 1 - low[1]) << 21) |
      static_cast<std::int64_t>(v[2] + 1 - low[2]);
  };
  std::unordered_map<std::int64_t, std::size_t> lastPosition;
  for (std::size_t i = 0; i < walk.size(); ++i)
  {
    lastPosition[key(walk[i])] = i;
  }
  std::vector<Voxel> path;
  std::size_t p = 0;
  while (true)
  {
    if (path.empty() || path.back() != walk[p])
    {
      path.push_back(walk[p]);
    }
    std::size_t farthest = p;
    for (int dz = -1; dz <= 1; ++dz)
    {
      for (int dy = -1; dy <= 1; ++dy)
      {
        for (int dx = -1; dx <= 1; ++dx)
        {
          const Voxel n{ { walk[p][0] + dx, walk[p][1] + dy, walk[p][2] + dz } };
          const auto it = lastPosition.find(key(n));
          if (it != lastPosition.end())
          {
            farthest = std::max(farthest, it->second);
          }
        }
      }
    }
    if (farthest == p)
    {
      break; // the end of the walk
    }
    p = farthest;
  }
  return path;
}

// ---- Voxelization -------------------------------------------------------------------------------

namespace
{

// A manual helix's voxel path as a set of global voxel indices with its bounding box.
struct VoxelPathSet
{
  int shape;
  std::array<int, 6> box;
  std::unordered_map<std::int64_t, char> voxels;
};

struct VoxelizeContext
{
  const Scene* scene;
  const Grid* grid;
  const VoxelizeOptions* options;
  std::vector<Shape> shapes;
  std::vector<char> isManual;
  std::vector<VoxelPathSet> paths;
  dmat3 indexToPhysical;            // direction * diag(spacing)
  double halfDiagonal;              // largest distance from a voxel centre to its box
  std::vector<dvec3> sampleOffsets; // physical offsets of the n^3 stratified samples

  std::int64_t GlobalIndex(int i, int j, int k) const
  {
    return static_cast<std::int64_t>(i) +
      static_cast<std::int64_t>(this->grid->dims[0]) *
      (static_cast<std::int64_t>(j) + static_cast<std::int64_t>(this->grid->dims[1]) * k);
  }

  // The last manual-helix shape whose path holds voxel (i, j, k), -1 if none.
  int ManualTop(int i, int j, int k) const
  {
    for (auto it = this->paths.rbegin(); it != this->paths.rend(); ++it)
    {
      const std::array<int, 6>& b = it->box;
      if (i < b[0] || i > b[1] || j < b[2] || j > b[3] || k < b[4] || k > b[5])
      {
        continue;
      }
      if (it->voxels.count(this->GlobalIndex(i, j, k)))
      {
        return it->shape;
      }
    }
    return -1;
  }

  // Painter's order with manual helices covering exactly their path voxels.
  int TopShape(dvec3 p, int manualTop) const
  {
    for (int k = static_cast<int>(this->shapes.size()) - 1; k >= 0; --k)
    {
      if (this->isManual[k])
      {
        if (k == manualTop)
        {
          return k;
        }
      }
      else if (ShapeContains(this->shapes[k], p))
      {
        return k;
      }
    }
    return -1;
  }

  double Level(int shape) const
  {
    return shape < 0 ? this->scene->GetBackgroundLevel() : this->shapes[shape].level;
  }

  int Label(int shape) const { return shape < 0 ? 0 : this->shapes[shape].label; }

  // True if some analytic boundary may cross the voxel box around centre p.
  bool NearBoundary(dvec3 p) const
  {
    for (std::size_t k = 0; k < this->shapes.size(); ++k)
    {
      if (!this->isManual[k] && ShapeDistanceLowerBound(this->shapes[k], p) <= this->halfDiagonal)
      {
        return true;
      }
    }
    return false;
  }

  // Gray value (partial-volume mean of the levels) and label of voxel (i, j, k).
  double Voxel(int i, int j, int k, int& label) const
  {
    const dvec3 centre = this->grid->origin + this->indexToPhysical * dvec3(i, j, k);
    const int manualTop = this->paths.empty() ? -1 : this->ManualTop(i, j, k);
    const int top = this->TopShape(centre, manualTop);
    label = this->Label(top);
    if (this->options->manual)
    {
      return this->options->manualGrayValue;
    }
    if (this->sampleOffsets.size() <= 1 || !this->NearBoundary(centre))
    {
      return this->Level(top);
    }
    double sum = 0.0;
    for (const dvec3& offset : this->sampleOffsets)
    {
      sum += this->Level(this->TopShape(centre + offset, manualTop));
    }
    return sum / static_cast<double>(this->sampleOffsets.size());
  }
};

// Normalized Gaussian kernel truncated at 4 sigma (a single tap for sigma = 0).
std::vector<double> GaussianKernel(double sigma)
{
  if (!(sigma > 0.0))
  {
    return { 1.0 };
  }
  const int radius = static_cast<int>(std::ceil(4.0 * sigma));
  std::vector<double> w(2 * radius + 1);
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i)
  {
    w[i + radius] = std::exp(-0.5 * Square(i / sigma));
    sum += w[i + radius];
  }
  for (double& x : w)
  {
    x /= sum;
  }
  return w;
}

// One separable convolution pass along `axis` over one slice of the padded block (dims n, x
// fastest): the slice z = `slice` for the x and y passes, y = `slice` for the z pass. Reads are
// clamped to the block. The block equals the whole grid where it meets the grid edge and is
// padded by the kernel radius elsewhere, so every value later used is extent-independent.
void ConvolveSlice(const double* in,
  double* out,
  const std::array<int, 3>& n,
  int axis,
  const std::vector<double>& w,
  int slice)
{
  const int radius = static_cast<int>(w.size() / 2);
  const std::ptrdiff_t stride[3] = { 1, n[0], static_cast<std::ptrdiff_t>(n[0]) * n[1] };
  const int fixedAxis = axis == 2 ? 1 : 2;
  const int freeAxis = axis == 0 ? 1 : 0;
  for (int u = 0; u < n[freeAxis]; ++u)
  {
    const std::ptrdiff_t base = u * stride[freeAxis] + slice * stride[fixedAxis];
    for (int c = 0; c < n[axis]; ++c)
    {
      double sum = 0.0;
      for (int t = -radius; t <= radius; ++t)
      {
        const int cc = std::min(n[axis] - 1, std::max(0, c + t));
        sum += w[t + radius] * in[base + cc * stride[axis]];
      }
      out[base + c * stride[axis]] = sum;
    }
  }
}

} // namespace

VoxelizeStatus Voxelize(const Scene& scene,
  const Grid& grid,
  const Extent& extent,
  const VoxelizeOptions& options,
  const VoxelBuffers& buffers,
  std::string* error)
{
  const auto fail = [&](const std::string& why)
  {
    if (error)
    {
      *error = why;
    }
    return VoxelizeStatus::InvalidArguments;
  };
  std::string problem = grid.Validate();
  if (problem.empty())
  {
    problem = scene.Validate();
  }
  if (!problem.empty())
  {
    return fail(problem);
  }
  if (options.supersampling < 1)
  {
    return fail("supersampling must be >= 1, got " + std::to_string(options.supersampling));
  }
  if (!(options.psfSigma.x >= 0.0 && options.psfSigma.y >= 0.0 && options.psfSigma.z >= 0.0) ||
    !Finite(options.psfSigma))
  {
    return fail("PSF sigma must be >= 0 and finite");
  }
  if (!(options.noiseStdDev >= 0.0) || !std::isfinite(options.noiseStdDev))
  {
    return fail("noise standard deviation must be >= 0 and finite");
  }
  if (!std::isfinite(options.manualGrayValue))
  {
    return fail("manual gray value must be finite");
  }
  if (buffers.gray)
  {
    // Every gray value is a mean of levels (the PSF is a normalized convolution) plus noise of
    // at most kMaxNoiseDeviate standard deviations: the sum of a voxel's samples and the noisy
    // value must be finite, and fit a float output (1e308 overflowed the sum or the noise to
    // +-inf, 1e39 the float).
    double level = std::abs(scene.GetBackgroundLevel());
    for (const Shape& s : scene.Shapes())
    {
      level = std::max(level, std::abs(s.level));
    }
    const double samples = static_cast<double>(options.supersampling) * options.supersampling *
      options.supersampling;
    const double reach = options.manual ? std::abs(options.manualGrayValue)
                                        : level + kMaxNoiseDeviate * options.noiseStdDev;
    const bool toFloat = buffers.grayType == ScalarType::Float32;
    if (!std::isfinite(options.manual ? reach : level * samples) || !std::isfinite(reach) ||
      (toFloat && !(reach <= std::numeric_limits<float>::max())))
    {
      std::ostringstream msg;
      msg << "gray values could reach " << reach << " (levels up to " << level
          << (options.manual ? ", manual gray value " : ", noise standard deviation ")
          << (options.manual ? options.manualGrayValue : options.noiseStdDev) << "), beyond "
          << (toFloat ? "the float32 range (3.40282e+38)" : "the finite doubles")
          << ": lower the levels or the noise";
      return fail(msg.str());
    }
  }
  const std::size_t count = ExtentSize(extent);
  if (count == 0)
  {
    return VoxelizeStatus::Ok;
  }
  const Extent whole = grid.WholeExtent();
  for (int a = 0; a < 3; ++a)
  {
    if (extent[2 * a] < whole[2 * a] || extent[2 * a + 1] > whole[2 * a + 1])
    {
      return fail("extent lies outside the whole extent of the grid");
    }
  }

  VoxelizeContext ctx;
  ctx.scene = &scene;
  ctx.grid = &grid;
  ctx.options = &options;
  ctx.shapes = scene.Shapes();
  ctx.isManual.resize(ctx.shapes.size());
  for (std::size_t k = 0; k < ctx.shapes.size(); ++k)
  {
    ctx.isManual[k] = ctx.shapes[k].kind == ShapeKind::ManualHelix;
    if (!ctx.isManual[k])
    {
      continue;
    }
    VoxelPathSet path{
      static_cast<int>(k), { { 1 << 30, -(1 << 30), 1 << 30, -(1 << 30), 1 << 30, -(1 << 30) } }, {}
    };
    std::string helixProblem;
    const std::vector<std::array<int, 3>> voxels =
      ManualHelixVoxels(ctx.shapes[k], grid, &helixProblem);
    if (!helixProblem.empty())
    {
      return fail("shape " + std::to_string(k) + ": " + helixProblem);
    }
    for (const std::array<int, 3>& v : voxels)
    {
      if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= grid.dims[0] || v[1] >= grid.dims[1] ||
        v[2] >= grid.dims[2])
      {
        continue;
      }
      for (int a = 0; a < 3; ++a)
      {
        path.box[2 * a] = std::min(path.box[2 * a], v[a]);
        path.box[2 * a + 1] = std::max(path.box[2 * a + 1], v[a]);
      }
      path.voxels[ctx.GlobalIndex(v[0], v[1], v[2])] = 1;
    }
    ctx.paths.push_back(std::move(path));
  }
  ctx.indexToPhysical = grid.direction *
    dmat3(dvec3(grid.spacing.x, 0, 0), dvec3(0, grid.spacing.y, 0), dvec3(0, 0, grid.spacing.z));
  ctx.halfDiagonal = 0.0;
  for (const dvec3 corner : { dvec3(1, 1, 1), dvec3(-1, 1, 1), dvec3(1, -1, 1), dvec3(1, 1, -1) })
  {
    ctx.halfDiagonal = std::max(ctx.halfDiagonal, 0.5 * glm::length(ctx.indexToPhysical * corner));
  }
  ctx.halfDiagonal *= 1.0 + 1e-9; // rounding must not make a boundary voxel look uniform
  const int n = options.supersampling;
  for (int c = 0; c < n; ++c)
  {
    for (int b = 0; b < n; ++b)
    {
      for (int a = 0; a < n; ++a)
      {
        const dvec3 offset = (dvec3(a, b, c) + 0.5) / static_cast<double>(n) - 0.5;
        ctx.sampleOffsets.push_back(ctx.indexToPhysical * offset);
      }
    }
  }

  const bool blur = !options.manual &&
    (options.psfSigma.x > 0.0 || options.psfSigma.y > 0.0 || options.psfSigma.z > 0.0);
  const bool noisy = !options.manual && options.noiseStdDev > 0.0;
  const std::uint64_t key = NoiseKey(options.seed);
  const int threads = ThreadCount(options);
  const std::array<int, 3> size{
    { extent[1] - extent[0] + 1, extent[3] - extent[2] + 1, extent[5] - extent[4] + 1 }
  };
  const auto outIndex = [&](int i, int j, int k)
  {
    return static_cast<std::size_t>(i - extent[0]) +
      static_cast<std::size_t>(size[0]) *
      (static_cast<std::size_t>(j - extent[2]) +
        static_cast<std::size_t>(size[1]) * (k - extent[4]));
  };
  const auto finish = [&](double gray, int i, int j, int k)
  {
    if (noisy)
    {
      gray += options.noiseStdDev *
        GaussianNoise(key, static_cast<std::uint64_t>(ctx.GlobalIndex(i, j, k)));
    }
    if (buffers.gray)
    {
      StoreScalar(gray, buffers.grayType, buffers.gray, outIndex(i, j, k));
    }
  };

  if (!blur)
  {
    const auto slab = [&](int z)
    {
      const int k = extent[4] + z;
      for (int j = extent[2]; j <= extent[3]; ++j)
      {
        for (int i = extent[0]; i <= extent[1]; ++i)
        {
          int label = 0;
          const double gray = ctx.Voxel(i, j, k, label);
          if (buffers.labels)
          {
            StoreScalar(label, buffers.labelType, buffers.labels, outIndex(i, j, k));
          }
          finish(gray, i, j, k);
        }
      }
    };
    if (!ParallelFor(size[2], threads, slab, options, 0.0, 1.0))
    {
      return VoxelizeStatus::Aborted;
    }
    return VoxelizeStatus::Ok;
  }

  // With a PSF: gray values of the extent padded by the kernel radius (clipped to the grid),
  // three separable passes, then crop, noise and conversion.
  const std::vector<double> kernels[3] = { GaussianKernel(options.psfSigma.x),
    GaussianKernel(options.psfSigma.y),
    GaussianKernel(options.psfSigma.z) };
  Extent padded;
  for (int a = 0; a < 3; ++a)
  {
    const int radius = static_cast<int>(kernels[a].size() / 2);
    padded[2 * a] = std::max(whole[2 * a], extent[2 * a] - radius);
    padded[2 * a + 1] = std::min(whole[2 * a + 1], extent[2 * a + 1] + radius);
  }
  const std::array<int, 3> pn{
    { padded[1] - padded[0] + 1, padded[3] - padded[2] + 1, padded[5] - padded[4] + 1 }
  };
  std::vector<double> work(ExtentSize(padded));
  std::vector<double> temp(work.size());
  const auto padIndex = [&](int i, int j, int k)
  {
    return static_cast<std::size_t>(i - padded[0]) +
      static_cast<std::size_t>(pn[0]) *
      (static_cast<std::size_t>(j - padded[2]) + static_cast<std::size_t>(pn[1]) * (k - padded[4]));
  };
  const auto fill = [&](int z)
  {
    const int k = padded[4] + z;
    for (int j = padded[2]; j <= padded[3]; ++j)
    {
      for (int i = padded[0]; i <= padded[1]; ++i)
      {
        int label = 0;
        work[padIndex(i, j, k)] = ctx.Voxel(i, j, k, label);
        const bool inExtent = i >= extent[0] && i <= extent[1] && j >= extent[2] &&
          j <= extent[3] && k >= extent[4] && k <= extent[5];
        if (inExtent && buffers.labels)
        {
          StoreScalar(label, buffers.labelType, buffers.labels, outIndex(i, j, k));
        }
      }
    }
  };
  if (!ParallelFor(pn[2], threads, fill, options, 0.0, 0.7))
  {
    return VoxelizeStatus::Aborted;
  }
  // x and y passes run per z slice, the z pass per y slice.
  const auto passX = [&](int z) { ConvolveSlice(work.data(), temp.data(), pn, 0, kernels[0], z); };
  const auto passY = [&](int z) { ConvolveSlice(temp.data(), work.data(), pn, 1, kernels[1], z); };
  const auto passZ = [&](int y) { ConvolveSlice(work.data(), temp.data(), pn, 2, kernels[2], y); };
  if (!ParallelFor(pn[2], threads, passX, options, 0.7, 0.08) ||
    !ParallelFor(pn[2], threads, passY, options, 0.78, 0.08) ||
    !ParallelFor(pn[1], threads, passZ, options, 0.86, 0.08))
  {
    return VoxelizeStatus::Aborted;
  }
  const auto store = [&](int z)
  {
    const int k = extent[4] + z;
    for (int j = extent[2]; j <= extent[3]; ++j)
    {
      for (int i = extent[0]; i <= extent[1]; ++i)
      {
        finish(temp[padIndex(i, j, k)], i, j, k);
      }
    }
  };
  if (!ParallelFor(size[2], threads, store, options, 0.94, 0.06))
  {
    return VoxelizeStatus::Aborted;
  }
  return VoxelizeStatus::Ok;
}

} // namespace phantom
} // namespace avol
