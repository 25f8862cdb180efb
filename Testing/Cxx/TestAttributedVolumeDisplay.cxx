// Tests vtkAttributedVolumeDisplay, the private helper that composites the CPU ray caster's
// RGBA + depth image into a VTK render window.
//
// A stand-in for the volume mapper (a vtkVolumeMapper subclass inside a vtkVolume, or a bare
// prop) is rendered in the renderer's volumetric pass, where vtkVolume calls
// vtkVolumeMapper::Render. It calls ReadDepth(), makes a synthetic image of a tilted plane that
// cuts through an opaque polygon, and Draw()s it. The test then reads the window's colour and
// z-buffer back and compares them, pixel by pixel, with a reference render without the volume
// and with a CPU emulation of the compositing rules:
// - the synthetic surface wins (its colour and depth) where it is in front of the polygon,
//   the polygon's colour and depth stay where it is behind;
// - semi-transparent pixels blend over what is behind (premultiplied "over") and write no
//   depth (a volume drawn later sees through them); opaque ones write theirs;
// - pixels with alpha 0 or depth 1 leave colour and depth untouched;
// - ReadDepth() returned the opaque depth (that of the polygon, analytically known);
// - several renderers in one window each composite only into their own viewport;
// - reduced-resolution images are scaled to the viewport (nearest and bilinear colour);
// - a window resize, a lost context (Finalize) and hostile GL state are survived;
// - the GL state seen by the mapper is the same before and after ReadDepth()/Draw(), and
//   vtkOpenGLState's cache agrees with OpenGL;
// - tiled rendering (vtkWindowToImageFilter::SetScale) gives exactly the direct large render.
// MSAA (VTK's default, 4 samples on llvmpipe) and no MSAA are both covered.

#include "../../Mapper/vtkAttributedVolumeDisplay.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLState.h"
#include "vtkPlaneSource.h"
#include "vtkPolyDataMapper.h"
#include "vtkProp.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkVolumeMapper.h"
#include "vtkWindowToImageFilter.h"
#include "vtk_glew.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace
{
int Failures = 0;

void Fail(const std::string& msg)
{
  ++Failures;
  std::printf("FAILED: %s\n", msg.c_str());
}

void Check(bool ok, const std::string& msg)
{
  if (!ok)
  {
    Fail(msg);
  }
}

//------------------------------------------------------------------------------
// The synthetic "volume" image: the plane z = Slope * x, limited to |x| < XMax, |y| < YMax,
// seen through the renderer's camera, with bands that exercise the compositing rules and a
// frame of Border texels at depth 0 (always in front) around the image.
struct Image
{
  int W = 0, H = 0;
  std::vector<unsigned char> RGBA;
  std::vector<float> Depth;
};

struct SynthParams
{
  double Slope = 0.8;
  double XMax = 1.3;
  double YMax = 1.0;
  int Phase = 0; // changes the colours, to catch stale textures
  int Border = 2;
};

const unsigned char BorderColor[4] = { 255, 0, 255, 255 };
const unsigned char SemiAlpha = 128;

void Project(const double m[16], const double p[3], double out[3])
{
  double c[4];
  for (int r = 0; r < 4; ++r)
  {
    c[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
  }
  out[0] = c[0] / c[3];
  out[1] = c[1] / c[3];
  out[2] = c[2] / c[3];
}

void CompositeMatrices(vtkRenderer* ren, double m[16], double minv[16])
{
  vtkMatrix4x4* mat = ren->GetActiveCamera()->GetCompositeProjectionTransformMatrix(
    ren->GetTiledAspectRatio(), -1, 1);
  vtkMatrix4x4::DeepCopy(m, mat);
  vtkMatrix4x4::Invert(m, minv);
}

// Window depth of the polygon (the plane z = 0, perpendicular to the view direction).
double PolygonDepth(vtkRenderer* ren)
{
  double m[16], minv[16];
  CompositeMatrices(ren, m, minv);
  const double origin[3] = { 0, 0, 0 };
  double ndc[3];
  Project(m, origin, ndc);
  return 0.5 * (ndc[2] + 1.0);
}

void MakeSynthetic(vtkRenderer* ren, int w, int h, const SynthParams& p, Image& img)
{
  img.W = w;
  img.H = h;
  img.RGBA.assign(static_cast<size_t>(w) * h * 4, 0);
  img.Depth.assign(static_cast<size_t>(w) * h, 1.0f);
  double m[16], minv[16];
  CompositeMatrices(ren, m, minv);
  for (int b = 0; b < h; ++b)
  {
    for (int a = 0; a < w; ++a)
    {
      const size_t idx = static_cast<size_t>(b) * w + a;
      unsigned char* c = &img.RGBA[4 * idx];
      if (a < p.Border || b < p.Border || a >= w - p.Border || b >= h - p.Border)
      {
        std::copy(BorderColor, BorderColor + 4, c);
        img.Depth[idx] = 0.0f;
        continue;
      }
      const double x = 2.0 * (a + 0.5) / w - 1.0;
      const double y = 2.0 * (b + 0.5) / h - 1.0;
      const double nearNdc[3] = { x, y, -1.0 }, farNdc[3] = { x, y, 1.0 };
      double pn[3], pf[3];
      Project(minv, nearNdc, pn);
      Project(minv, farNdc, pf);
      const double d[3] = { pf[0] - pn[0], pf[1] - pn[1], pf[2] - pn[2] };
      const double denom = d[2] - p.Slope * d[0];
      if (std::abs(denom) < 1e-12)
      {
        continue;
      }
      const double t = -(pn[2] - p.Slope * pn[0]) / denom;
      const double hit[3] = { pn[0] + t * d[0], pn[1] + t * d[1], pn[2] + t * d[2] };
      if (t <= 0.0 || t >= 1.0 || std::abs(hit[0]) >= p.XMax || std::abs(hit[1]) >= p.YMax)
      {
        continue; // no surface: alpha 0, depth 1
      }
      double ndc[3];
      Project(m, hit, ndc);
      const float depth = static_cast<float>(0.5 * (ndc[2] + 1.0));
      // The pattern is fixed to the surface (world coordinates), not to the image, so that
      // images of different resolutions or tiles show the same thing. Blue is a steep
      // sawtooth in x so that nearest and bilinear scaling differ clearly.
      const double v = (hit[1] + p.YMax) / (2.0 * p.YMax);
      const int stripe = static_cast<int>(std::floor((hit[0] + p.XMax) * 24.0)) % 8;
      unsigned char rgba[4] = { static_cast<unsigned char>(200 + 40 * (p.Phase % 2)),
        static_cast<unsigned char>(30 + 20 * (p.Phase % 3)),
        static_cast<unsigned char>(stripe * 32),
        255 };
      if (v >= 0.40 && v < 0.47)
      {
        // alpha 0 with a valid depth and a loud colour: must be discarded
        rgba[0] = rgba[1] = rgba[2] = 255;
        rgba[3] = 0;
      }
      else if (v >= 0.53 && v < 0.60)
      {
        // opaque colour but "no surface" depth: must be discarded
        rgba[0] = rgba[1] = rgba[2] = 255;
        img.Depth[idx] = 1.0f;
        std::copy(rgba, rgba + 4, c);
        continue;
      }
      else if (v >= 0.66 && v < 0.74)
      {
        rgba[0] = 40;
        rgba[1] = 60;
        rgba[2] = 230;
        rgba[3] = SemiAlpha;
      }
      std::copy(rgba, rgba + 4, c);
      img.Depth[idx] = depth;
    }
  }
}

//------------------------------------------------------------------------------
// GL state as OpenGL reports it and as vtkOpenGLState caches it.
struct GLSnapshot
{
  std::vector<std::pair<std::string, int>> Values;
  void Add(const char* name, int v) { this->Values.emplace_back(name, v); }
};

GLSnapshot Snapshot(vtkOpenGLState* s)
{
  GLSnapshot snap;
  GLint v[4];
  glGetIntegerv(GL_VIEWPORT, v);
  snap.Add("viewport.x", v[0]);
  snap.Add("viewport.y", v[1]);
  snap.Add("viewport.w", v[2]);
  snap.Add("viewport.h", v[3]);
  glGetIntegerv(GL_SCISSOR_BOX, v);
  snap.Add("scissor.x", v[0]);
  snap.Add("scissor.y", v[1]);
  snap.Add("scissor.w", v[2]);
  snap.Add("scissor.h", v[3]);
  snap.Add("GL_SCISSOR_TEST", glIsEnabled(GL_SCISSOR_TEST));
  snap.Add("GL_DEPTH_TEST", glIsEnabled(GL_DEPTH_TEST));
  snap.Add("GL_BLEND", glIsEnabled(GL_BLEND));
  snap.Add("GL_CULL_FACE", glIsEnabled(GL_CULL_FACE));
  const GLenum ints[] = { GL_DEPTH_FUNC,
    GL_BLEND_SRC_RGB,
    GL_BLEND_DST_RGB,
    GL_BLEND_SRC_ALPHA,
    GL_BLEND_DST_ALPHA,
    GL_ACTIVE_TEXTURE,
    GL_PACK_ALIGNMENT,
    GL_UNPACK_ALIGNMENT,
    GL_DRAW_FRAMEBUFFER_BINDING,
    GL_READ_FRAMEBUFFER_BINDING };
  const char* intNames[] = { "GL_DEPTH_FUNC",
    "GL_BLEND_SRC_RGB",
    "GL_BLEND_DST_RGB",
    "GL_BLEND_SRC_ALPHA",
    "GL_BLEND_DST_ALPHA",
    "GL_ACTIVE_TEXTURE",
    "GL_PACK_ALIGNMENT",
    "GL_UNPACK_ALIGNMENT",
    "GL_DRAW_FRAMEBUFFER_BINDING",
    "GL_READ_FRAMEBUFFER_BINDING" };
  for (size_t i = 0; i < sizeof(ints) / sizeof(ints[0]); ++i)
  {
    GLint x = 0;
    glGetIntegerv(ints[i], &x);
    snap.Add(intNames[i], x);
  }
  GLboolean mask = 0;
  glGetBooleanv(GL_DEPTH_WRITEMASK, &mask);
  snap.Add("GL_DEPTH_WRITEMASK", mask);
  GLboolean cmask[4];
  glGetBooleanv(GL_COLOR_WRITEMASK, cmask);
  snap.Add("GL_COLOR_WRITEMASK", cmask[0] + 2 * cmask[1] + 4 * cmask[2] + 8 * cmask[3]);

  // The vtkOpenGLState cache must agree with OpenGL, or later VTK code would skip state changes.
  s->vtkglGetIntegerv(GL_VIEWPORT, v);
  snap.Add("cache.viewport.x", v[0]);
  snap.Add("cache.viewport.y", v[1]);
  snap.Add("cache.viewport.w", v[2]);
  snap.Add("cache.viewport.h", v[3]);
  s->vtkglGetIntegerv(GL_SCISSOR_BOX, v);
  snap.Add("cache.scissor.x", v[0]);
  snap.Add("cache.scissor.y", v[1]);
  snap.Add("cache.scissor.w", v[2]);
  snap.Add("cache.scissor.h", v[3]);
  snap.Add("cache.GL_SCISSOR_TEST", s->GetEnumState(GL_SCISSOR_TEST));
  snap.Add("cache.GL_DEPTH_TEST", s->GetEnumState(GL_DEPTH_TEST));
  snap.Add("cache.GL_BLEND", s->GetEnumState(GL_BLEND));
  snap.Add("cache.GL_CULL_FACE", s->GetEnumState(GL_CULL_FACE));
  GLint x = 0;
  s->vtkglGetIntegerv(GL_DEPTH_FUNC, &x);
  snap.Add("cache.GL_DEPTH_FUNC", x);
  s->vtkglGetIntegerv(GL_BLEND_SRC_RGB, &x);
  snap.Add("cache.GL_BLEND_SRC_RGB", x);
  s->vtkglGetIntegerv(GL_BLEND_DST_RGB, &x);
  snap.Add("cache.GL_BLEND_DST_RGB", x);
  s->vtkglGetIntegerv(GL_BLEND_SRC_ALPHA, &x);
  snap.Add("cache.GL_BLEND_SRC_ALPHA", x);
  s->vtkglGetIntegerv(GL_BLEND_DST_ALPHA, &x);
  snap.Add("cache.GL_BLEND_DST_ALPHA", x);
  s->vtkglGetBooleanv(GL_DEPTH_WRITEMASK, &mask);
  snap.Add("cache.GL_DEPTH_WRITEMASK", mask);
  return snap;
}

void CompareSnapshots(const GLSnapshot& before,
  const GLSnapshot& after,
  const char* what,
  std::vector<std::string>& errors)
{
  for (size_t i = 0; i < before.Values.size(); ++i)
  {
    if (before.Values[i].second != after.Values[i].second)
    {
      std::ostringstream msg;
      msg << what << " changed " << before.Values[i].first << " from " << before.Values[i].second
          << " to " << after.Values[i].second;
      errors.push_back(msg.str());
    }
  }
  // cache vs GL, after the call
  for (const auto& cached : after.Values)
  {
    if (cached.first.compare(0, 6, "cache.") != 0)
    {
      continue;
    }
    for (const auto& gl : after.Values)
    {
      if (gl.first == cached.first.substr(6) && gl.second != cached.second)
      {
        errors.push_back(std::string(what) + ": vtkOpenGLState cache (" +
          std::to_string(cached.second) + ") disagrees with GL (" + std::to_string(gl.second) +
          ") on " + gl.first);
      }
    }
  }
}

//------------------------------------------------------------------------------
// The stand-in for the volume: what a CPU volume mapper does in its Render(). Used from a
// custom prop's RenderVolumetricGeometry and from a vtkVolumeMapper subclass inside a vtkVolume.
struct StandIn
{
  vtkSmartPointer<vtkAttributedVolumeDisplay> Display;
  SynthParams Params;
  int Reduce = 1;             // image size = viewport size / Reduce
  bool ForwardRelease = true; // forward ReleaseGraphicsResources like a mapper does
  bool Perturb = false;       // hostile GL state around the calls: Draw must set what it needs

  // What the last render saw and drew.
  bool ReadOk = false;
  std::vector<float> Read;
  int ReadW = 0, ReadH = 0;
  Image Img;
  int Renders = 0;
  std::vector<std::string> StateErrors;

  int Render(vtkRenderer* ren)
  {
    vtkOpenGLRenderWindow* win =
      ren ? vtkOpenGLRenderWindow::SafeDownCast(ren->GetRenderWindow()) : nullptr;
    if (!win || !this->Display)
    {
      return 0;
    }
    vtkOpenGLState* st = win->GetState();
    // With Perturb, put GL into a state in which a careless quad would draw nothing or garbage
    // (through vtkOpenGLState, so its cache stays right); restored when these go out of scope.
    vtkOpenGLState::ScopedglDepthMask depthMaskSaver(st);
    vtkOpenGLState::ScopedglDepthFunc depthFuncSaver(st);
    vtkOpenGLState::ScopedglBlendFuncSeparate blendFuncSaver(st);
    vtkOpenGLState::ScopedglViewport viewportSaver(st);
    vtkOpenGLState::ScopedglActiveTexture activeTextureSaver(st);
    vtkOpenGLState::ScopedglEnableDisable depthTestSaver(st, GL_DEPTH_TEST);
    vtkOpenGLState::ScopedglEnableDisable blendSaver(st, GL_BLEND);
    vtkOpenGLState::ScopedglEnableDisable cullSaver(st, GL_CULL_FACE);
    GLint unpackAlignment = 4;
    st->vtkglGetIntegerv(GL_UNPACK_ALIGNMENT, &unpackAlignment);
    if (this->Perturb)
    {
      st->vtkglDepthMask(GL_FALSE);
      st->vtkglDepthFunc(GL_NEVER);
      st->vtkglBlendFuncSeparate(GL_ZERO, GL_ZERO, GL_ZERO, GL_ZERO);
      st->vtkglViewport(0, 0, 1, 1);
      st->vtkglActiveTexture(GL_TEXTURE3);
      st->vtkglDisable(GL_DEPTH_TEST);
      st->vtkglDisable(GL_BLEND);
      st->vtkglEnable(GL_CULL_FACE);
      st->vtkglCullFace(GL_FRONT_AND_BACK);
      st->vtkglPixelStorei(GL_UNPACK_ALIGNMENT, 8);
    }
    const GLSnapshot s0 = Snapshot(st);
    this->ReadOk = this->Display->ReadDepth(ren, this->Read, this->ReadW, this->ReadH);
    const GLSnapshot s1 = Snapshot(st);
    CompareSnapshots(s0, s1, "ReadDepth", this->StateErrors);
    if (!this->ReadOk)
    {
      return 0;
    }
    MakeSynthetic(
      ren, this->ReadW / this->Reduce, this->ReadH / this->Reduce, this->Params, this->Img);
    this->Display->Draw(
      ren, this->Img.RGBA.data(), this->Img.Depth.data(), this->Img.W, this->Img.H);
    const GLSnapshot s2 = Snapshot(st);
    CompareSnapshots(s1, s2, "Draw", this->StateErrors);
    if (this->Perturb)
    {
      st->vtkglCullFace(GL_BACK);
      st->vtkglPixelStorei(GL_UNPACK_ALIGNMENT, unpackAlignment);
    }
    ++this->Renders;
    return 1;
  }

  void Release(vtkWindow* w)
  {
    if (this->ForwardRelease && this->Display)
    {
      this->Display->ReleaseGraphicsResources(w);
    }
  }
};

// A bare prop that renders in the volumetric pass.
class TestVolumeProp : public vtkProp
{
public:
  static TestVolumeProp* New();
  vtkTypeMacro(TestVolumeProp, vtkProp);
  std::shared_ptr<StandIn> Vol;
  double Bounds[6] = { -1.3, 1.3, -1.0, 1.0, -1.05, 1.05 };
  double* GetBounds() override { return this->Bounds; }
  int RenderVolumetricGeometry(vtkViewport* vp) override
  {
    return this->Vol->Render(vtkRenderer::SafeDownCast(vp));
  }
  void ReleaseGraphicsResources(vtkWindow* w) override { this->Vol->Release(w); }

protected:
  TestVolumeProp() = default;
  ~TestVolumeProp() override = default;

private:
  TestVolumeProp(const TestVolumeProp&) = delete;
  void operator=(const TestVolumeProp&) = delete;
};
vtkStandardNewMacro(TestVolumeProp);

// A volume mapper, as vtkAttributedVolumeMapper will be: vtkVolume::RenderVolumetricGeometry
// calls its Render(ren, vol).
class TestVolumeMapper : public vtkVolumeMapper
{
public:
  static TestVolumeMapper* New();
  vtkTypeMacro(TestVolumeMapper, vtkVolumeMapper);
  std::shared_ptr<StandIn> Vol;
  void Render(vtkRenderer* ren, vtkVolume*) override { this->Vol->Render(ren); }
  void ReleaseGraphicsResources(vtkWindow* w) override { this->Vol->Release(w); }

protected:
  TestVolumeMapper() = default;
  ~TestVolumeMapper() override = default;

private:
  TestVolumeMapper(const TestVolumeMapper&) = delete;
  void operator=(const TestVolumeMapper&) = delete;
};
vtkStandardNewMacro(TestVolumeMapper);

//------------------------------------------------------------------------------
struct Scene
{
  vtkSmartPointer<vtkRenderer> Ren;
  std::shared_ptr<StandIn> Vol;  // null for an empty renderer
  vtkSmartPointer<vtkProp> Prop; // the TestVolumeProp or the vtkVolume
  std::string Name;
};

enum class Kind
{
  Empty,
  Prop,
  Volume
};

Scene MakeScene(const std::string& name,
  const double viewport[4],
  const double bg[3],
  vtkAttributedVolumeDisplay* display,
  Kind kind = Kind::Prop)
{
  Scene s;
  s.Name = name;
  s.Ren = vtkSmartPointer<vtkRenderer>::New();
  s.Ren->SetViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
  s.Ren->SetBackground(bg[0], bg[1], bg[2]);
  if (kind == Kind::Empty)
  {
    return s;
  }
  vtkNew<vtkPlaneSource> plane;
  plane->SetOrigin(-1.0, -0.75, 0.0);
  plane->SetPoint1(1.0, -0.75, 0.0);
  plane->SetPoint2(-1.0, 0.75, 0.0);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(plane->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.2, 0.8, 0.2);
  actor->GetProperty()->LightingOff();
  s.Ren->AddActor(actor);

  vtkCamera* cam = s.Ren->GetActiveCamera();
  cam->SetPosition(0.0, 0.0, 5.0);
  cam->SetFocalPoint(0.0, 0.0, 0.0);
  cam->SetViewUp(0.0, 1.0, 0.0);
  cam->SetViewAngle(30.0);
  cam->SetClippingRange(1.0, 20.0);

  s.Vol = std::make_shared<StandIn>();
  s.Vol->Display = display;
  if (kind == Kind::Prop)
  {
    auto prop = vtkSmartPointer<TestVolumeProp>::New();
    prop->Vol = s.Vol;
    s.Prop = prop;
  }
  else
  {
    // A tiny image as input: vtkVolume only renders a mapper that has one. Its bounds are
    // those of the synthetic surface, so culling and clipping-range resets see it.
    vtkNew<vtkImageData> image;
    image->SetDimensions(2, 2, 2);
    image->SetOrigin(-1.3, -1.0, -1.05);
    image->SetSpacing(2.6, 2.0, 2.1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
    std::fill_n(static_cast<unsigned char*>(image->GetScalarPointer()), 8, 0);
    auto mapper = vtkSmartPointer<TestVolumeMapper>::New();
    mapper->Vol = s.Vol;
    mapper->SetInputData(image);
    auto volume = vtkSmartPointer<vtkVolume>::New();
    volume->SetMapper(mapper);
    s.Prop = volume;
  }
  s.Ren->AddViewProp(s.Prop);
  return s;
}

//------------------------------------------------------------------------------
struct Frame
{
  int W = 0, H = 0;
  std::vector<unsigned char> RGBA;
  std::vector<float> Z;
};

Frame Capture(vtkRenderWindow* rw)
{
  Frame f;
  const int* size = rw->GetSize();
  f.W = size[0];
  f.H = size[1];
  vtkNew<vtkUnsignedCharArray> rgba;
  rw->GetRGBACharPixelData(0, 0, f.W - 1, f.H - 1, 0, rgba);
  f.RGBA.assign(rgba->GetPointer(0), rgba->GetPointer(0) + static_cast<size_t>(f.W) * f.H * 4);
  f.Z.resize(static_cast<size_t>(f.W) * f.H);
  rw->GetZbufferData(0, 0, f.W - 1, f.H - 1, f.Z.data());
  return f;
}

// Renders a reference frame without the volume props, then one with them.
void RenderPair(vtkRenderWindow* rw, std::vector<Scene>& scenes, Frame& ref, Frame& out)
{
  for (Scene& s : scenes)
  {
    if (s.Prop)
    {
      s.Prop->VisibilityOff();
    }
  }
  rw->Render();
  ref = Capture(rw);
  for (Scene& s : scenes)
  {
    if (s.Prop)
    {
      s.Prop->VisibilityOn();
      s.Vol->StateErrors.clear();
      s.Vol->ReadOk = false;
      s.Vol->Read.clear();
      s.Vol->Renders = 0;
    }
  }
  rw->Render();
  out = Capture(rw);
}

struct Counts
{
  int Front = 0;     // opaque synthetic in front of the polygon
  int Semi = 0;      // semi-transparent synthetic in front of polygon or background
  int Behind = 0;    // synthetic behind the polygon: polygon stays
  int OverBg = 0;    // opaque synthetic over the background
  int DiscAlpha = 0; // alpha 0: untouched
  int DiscDepth = 0; // depth 1: untouched
  int Border = 0;    // the depth-0 frame
  int Skipped = 0;   // edges and ties
  int Bad = 0;
  int PolygonDepthChecked = 0;
};

bool IsEdge(const Frame& ref, int x, int y)
{
  const bool poly = ref.Z[static_cast<size_t>(y) * ref.W + x] < 1.0f;
  for (int dy = -1; dy <= 1; ++dy)
  {
    for (int dx = -1; dx <= 1; ++dx)
    {
      const int xx = std::min(std::max(x + dx, 0), ref.W - 1);
      const int yy = std::min(std::max(y + dy, 0), ref.H - 1);
      if ((ref.Z[static_cast<size_t>(yy) * ref.W + xx] < 1.0f) != poly)
      {
        return true;
      }
    }
  }
  return false;
}

// CPU emulation of the display shader's colour for viewport pixel (i, j): premultiplied RGBA in
// [0,1]. Texels without a surface (alpha 0 or depth 1) count as transparent.
void ShaderColor(const Image& img, double px, double py, bool linear, double out[4])
{
  auto texel = [&](int a, int b, double c[4])
  {
    a = std::min(std::max(a, 0), img.W - 1);
    b = std::min(std::max(b, 0), img.H - 1);
    const size_t idx = static_cast<size_t>(b) * img.W + a;
    const unsigned char* t = &img.RGBA[4 * idx];
    const double alpha = img.Depth[idx] >= 1.0f ? 0.0 : t[3] / 255.0;
    for (int k = 0; k < 3; ++k)
    {
      c[k] = t[k] / 255.0 * alpha;
    }
    c[3] = alpha;
  };
  if (!linear)
  {
    texel(static_cast<int>(std::floor(px)), static_cast<int>(std::floor(py)), out);
    return;
  }
  const double qx = px - 0.5, qy = py - 0.5;
  const int a0 = static_cast<int>(std::floor(qx)), b0 = static_cast<int>(std::floor(qy));
  const double fx = qx - a0, fy = qy - b0;
  double c00[4], c10[4], c01[4], c11[4];
  texel(a0, b0, c00);
  texel(a0 + 1, b0, c10);
  texel(a0, b0 + 1, c01);
  texel(a0 + 1, b0 + 1, c11);
  for (int k = 0; k < 4; ++k)
  {
    out[k] = (1 - fy) * ((1 - fx) * c00[k] + fx * c10[k]) + fy * ((1 - fx) * c01[k] + fx * c11[k]);
  }
}

// Checks one renderer's viewport of `out` against `ref` and the prop's image. Marks the
// viewport's pixels in `covered`.
Counts VerifyScene(const Scene& s,
  bool linear,
  const Frame& ref,
  const Frame& out,
  std::vector<char>& covered,
  const std::string& label)
{
  Counts n;
  const std::string where = label + " [" + s.Name + "]";
  int W = 0, H = 0, x0 = 0, y0 = 0;
  s.Ren->GetTiledSizeAndOrigin(&W, &H, &x0, &y0);
  const StandIn* p = s.Vol.get();
  for (const std::string& e : p->StateErrors)
  {
    Fail(where + " GL state: " + e);
  }
  Check(p->ReadOk, where + ": ReadDepth returned false");
  Check(p->ReadW == W && p->ReadH == H,
    where + ": ReadDepth size " + std::to_string(p->ReadW) + "x" + std::to_string(p->ReadH) +
      " != viewport " + std::to_string(W) + "x" + std::to_string(H));
  if (!p->ReadOk || p->ReadW != W || p->ReadH != H || p->Read.size() != static_cast<size_t>(W) * H)
  {
    ++n.Bad;
    return n;
  }
  const Image& img = p->Img;
  Check(img.W == W / p->Reduce && img.H == H / p->Reduce, where + ": unexpected image size");
  const bool resampled = img.W != W || img.H != H;
  const bool useLinear = linear && resampled;
  const double d0 = PolygonDepth(s.Ren);
  int reportBudget = 10;
  auto report = [&](const std::string& msg)
  {
    ++n.Bad;
    if (reportBudget-- > 0)
    {
      Fail(where + ": " + msg);
    }
  };

  for (int j = 0; j < H; ++j)
  {
    for (int i = 0; i < W; ++i)
    {
      const int x = x0 + i, y = y0 + j;
      const size_t wi = static_cast<size_t>(y) * ref.W + x;
      covered[wi] = 1;
      const float refZ = ref.Z[wi];
      const float outZ = out.Z[wi];
      const unsigned char* rc = &ref.RGBA[4 * wi];
      const unsigned char* oc = &out.RGBA[4 * wi];
      const bool edge = IsEdge(ref, x, y);
      std::ostringstream at;
      at << "pixel (" << i << "," << j << ")";

      // ReadDepth: the opaque depth, identical to the reference z-buffer; the polygon's
      // analytic depth inside it, the cleared depth 1 outside.
      const float readZ = p->Read[static_cast<size_t>(j) * W + i];
      if (readZ != refZ)
      {
        report(at.str() + ": ReadDepth " + std::to_string(readZ) + " != reference z " +
          std::to_string(refZ));
      }
      if (!edge)
      {
        if (refZ < 1.0f)
        {
          ++n.PolygonDepthChecked;
          if (std::abs(readZ - d0) > 2e-6)
          {
            report(at.str() + ": ReadDepth " + std::to_string(readZ) + " != polygon depth " +
              std::to_string(d0));
          }
        }
        else if (readZ != 1.0f)
        {
          report(at.str() + ": ReadDepth on background " + std::to_string(readZ));
        }
      }

      // The texel the shader uses for depth and for the discard decision.
      const double px = (i + 0.5) * img.W / W, py = (j + 0.5) * img.H / H;
      const int ta = std::min(static_cast<int>(std::floor(px)), img.W - 1);
      const int tb = std::min(static_cast<int>(std::floor(py)), img.H - 1);
      const size_t ti = static_cast<size_t>(tb) * img.W + ta;
      const float ds = img.Depth[ti];
      const unsigned char as = img.RGBA[4 * ti + 3];

      auto expectUntouched = [&](int& counter)
      {
        ++counter;
        if (!std::equal(rc, rc + 4, oc) || outZ != refZ)
        {
          std::ostringstream m;
          m << at.str() << ": should be untouched, colour " << int(oc[0]) << "," << int(oc[1])
            << "," << int(oc[2]) << "," << int(oc[3]) << " z " << outZ << " vs reference "
            << int(rc[0]) << "," << int(rc[1]) << "," << int(rc[2]) << "," << int(rc[3]) << " z "
            << refZ;
          report(m.str());
        }
      };

      if (as == 0)
      {
        expectUntouched(n.DiscAlpha);
        continue;
      }
      if (ds >= 1.0f)
      {
        expectUntouched(n.DiscDepth);
        continue;
      }
      if (edge || std::abs(ds - refZ) < 1e-5)
      {
        ++n.Skipped;
        continue;
      }
      if (ds > refZ)
      {
        expectUntouched(n.Behind);
        continue;
      }
      // The synthetic surface wins: premultiplied "over" the reference, and its depth if it is
      // opaque (alpha byte 254 or 255); a translucent one leaves the reference's depth.
      double c[4];
      ShaderColor(img, px, py, useLinear, c);
      const bool exact = !useLinear && as == 255;
      const int tol = exact ? 0 : 2;
      const float expectedZ = as >= 254 ? ds : refZ;
      bool ok = std::abs(outZ - expectedZ) <= 1e-6f;
      int expected[3];
      for (int k = 0; k < 3; ++k)
      {
        expected[k] = static_cast<int>(std::lround(255.0 * (c[k] + rc[k] / 255.0 * (1.0 - c[3]))));
        ok = ok && std::abs(expected[k] - oc[k]) <= tol;
      }
      if (ds == 0.0f)
      {
        ++n.Border;
      }
      else if (as != 255)
      {
        ++n.Semi;
      }
      else if (refZ < 1.0f)
      {
        ++n.Front;
      }
      else
      {
        ++n.OverBg;
      }
      if (!ok)
      {
        std::ostringstream m;
        m << at.str() << ": synthetic should win, colour " << int(oc[0]) << "," << int(oc[1]) << ","
          << int(oc[2]) << " z " << outZ << " expected " << expected[0] << "," << expected[1] << ","
          << expected[2] << " z " << expectedZ << " (reference z " << refZ << ")";
        report(m.str());
      }
    }
  }
  std::printf("%s: front %d semi %d behind %d overBg %d discAlpha %d discDepth %d border %d "
              "skipped %d polygonDepth %d bad %d\n",
    where.c_str(),
    n.Front,
    n.Semi,
    n.Behind,
    n.OverBg,
    n.DiscAlpha,
    n.DiscDepth,
    n.Border,
    n.Skipped,
    n.PolygonDepthChecked,
    n.Bad);
  return n;
}

// Pixels outside every checked viewport must be exactly as in the reference.
void VerifyUncovered(const Frame& ref,
  const Frame& out,
  const std::vector<char>& covered,
  const std::string& label)
{
  int bad = 0, count = 0;
  for (size_t wi = 0; wi < covered.size(); ++wi)
  {
    if (covered[wi])
    {
      continue;
    }
    ++count;
    if (!std::equal(&ref.RGBA[4 * wi], &ref.RGBA[4 * wi] + 4, &out.RGBA[4 * wi]) ||
      ref.Z[wi] != out.Z[wi])
    {
      if (bad++ < 5)
      {
        Fail(label + ": pixel (" + std::to_string(wi % ref.W) + "," + std::to_string(wi / ref.W) +
          ") outside the volume viewports was changed");
      }
    }
  }
  std::printf(
    "%s: %d pixels outside the volume viewports, %d changed\n", label.c_str(), count, bad);
}

void CheckFrameSize(const Frame& f, vtkRenderWindow* rw, const std::string& label)
{
  Check(f.W == rw->GetSize()[0] && f.H == rw->GetSize()[1], label + ": frame size");
}

// The single-renderer checks shared by several stages.
void VerifySingle(vtkRenderWindow* rw,
  std::vector<Scene>& scenes,
  bool linear,
  const std::string& label,
  bool requireAll = true)
{
  Frame ref, out;
  RenderPair(rw, scenes, ref, out);
  CheckFrameSize(out, rw, label);
  std::vector<char> covered(static_cast<size_t>(out.W) * out.H, 0);
  const Counts n = VerifyScene(scenes[0], linear, ref, out, covered, label);
  Check(n.Bad == 0, label + ": " + std::to_string(n.Bad) + " wrong pixels");
  Check(scenes[0].Vol->Renders == 1, label + ": the volume was not rendered once");
  if (requireAll)
  {
    Check(n.Front > 50, label + ": too few pixels in front of the polygon");
    Check(n.Behind > 50, label + ": too few pixels behind the polygon");
    Check(n.Semi > 50, label + ": too few semi-transparent pixels");
    Check(n.OverBg > 20, label + ": too few pixels over the background");
    Check(n.DiscAlpha > 50, label + ": too few alpha-0 pixels");
    Check(n.DiscDepth > 50, label + ": too few depth-1 pixels");
    Check(n.Border > 50, label + ": too few border pixels");
    Check(n.PolygonDepthChecked > 1000, label + ": too few polygon depth checks");
    Check(n.Skipped < out.W * out.H / 10, label + ": too many skipped pixels");
  }
  VerifyUncovered(ref, out, covered, label);
}

} // namespace

//------------------------------------------------------------------------------
int TestAttributedVolumeDisplay(int, char*[])
{
  std::setvbuf(stdout, nullptr, _IOLBF, 0); // keep the log in order with VTK's messages
  // API guards that need no window.
  {
    vtkNew<vtkAttributedVolumeDisplay> display;
    std::vector<float> depth(3, 0.5f);
    int w = -1, h = -1;
    Check(!display->ReadDepth(nullptr, depth, w, h) && depth.empty() && w == 0 && h == 0,
      "ReadDepth(nullptr) must fail and leave depth empty");
    vtkNew<vtkRenderer> lonely;
    depth.assign(3, 0.5f);
    Check(!display->ReadDepth(lonely, depth, w, h) && depth.empty(),
      "ReadDepth without a render window must fail");
    const unsigned char rgba[4] = { 1, 2, 3, 4 };
    const float z = 0.5f;
    display->Draw(nullptr, rgba, &z, 1, 1);
    display->Draw(lonely, rgba, &z, 1, 1); // no window: ignored
    display->ReleaseGraphicsResources(nullptr);
  }

  // Closing a window (Finalize, destruction) closes its X connection; if it is the server's
  // last client, Xvfb as started by xvfb-run (without -noreset) resets, and a window opened right
  // after can fail with "bad X server connection". This window keeps a connection open
  // throughout.
  vtkNew<vtkRenderWindow> keeper;
  keeper->SetSize(8, 8);
  keeper->Render();

  const double bg[3] = { 0.1, 0.1, 0.3 };

  // 1. One renderer, full viewport, multisampling as VTK defaults to it; a vtkVolume whose
  //    mapper calls the display from vtkVolumeMapper::Render.
  {
    vtkNew<vtkRenderWindow> rw;
    rw->SetSize(240, 180);
    vtkNew<vtkAttributedVolumeDisplay> display;
    display->LinearInterpolationOff();
    const double full[4] = { 0, 0, 1, 1 };
    std::vector<Scene> scenes{ MakeScene("full", full, bg, display, Kind::Volume) };
    rw->AddRenderer(scenes[0].Ren);
    rw->Render();
    std::printf("window %s, multisamples %d\n", rw->GetClassName(), rw->GetMultiSamples());

    VerifySingle(rw, scenes, false, "1:1 frame 1");
    scenes[0].Vol->Params.Phase = 1; // new colours, same size: same textures, new contents
    VerifySingle(rw, scenes, false, "1:1 frame 2 (texture reuse)");

    // 2. Reduced resolution, nearest and bilinear.
    scenes[0].Vol->Reduce = 2;
    VerifySingle(rw, scenes, false, "1/2 nearest");
    scenes[0].Vol->Reduce = 3;
    scenes[0].Vol->Params.Phase = 2;
    VerifySingle(rw, scenes, false, "1/3 nearest");
    display->LinearInterpolationOn();
    scenes[0].Vol->Reduce = 2;
    VerifySingle(rw, scenes, true, "1/2 linear");
    scenes[0].Vol->Reduce = 1;
    VerifySingle(rw, scenes, true, "1:1 with linear on (exact copy)");

    // 3. A window resize: new viewport size, textures re-created.
    rw->SetSize(200, 150);
    VerifySingle(rw, scenes, true, "resized 200x150");

    // Hostile GL state around the calls, and an image with odd row length (25 x 18) uploaded
    // while GL_UNPACK_ALIGNMENT is 8.
    scenes[0].Vol->Perturb = true;
    VerifySingle(rw, scenes, true, "perturbed state 1:1");
    scenes[0].Vol->Reduce = 8;
    scenes[0].Vol->Params.Border = 1;
    VerifySingle(rw, scenes, true, "perturbed state 1/8 linear (25x18)");
    display->LinearInterpolationOff();
    scenes[0].Vol->Params.Phase = 3;
    VerifySingle(rw, scenes, false, "perturbed state 1/8 nearest (25x18)");
    display->LinearInterpolationOn();
    scenes[0].Vol->Perturb = false;
    scenes[0].Vol->Reduce = 1;
    scenes[0].Vol->Params.Border = 2;

    // 4. A lost context, with and without the mapper forwarding ReleaseGraphicsResources.
    rw->Finalize();
    VerifySingle(rw, scenes, true, "after Finalize (released)");
    scenes[0].Vol->ForwardRelease = false;
    rw->Finalize();
    VerifySingle(rw, scenes, true, "after Finalize (not released)");
    scenes[0].Vol->ForwardRelease = true;

    // A surface in a part of the image only (no border): Draw scissors its quad to the box of
    // the surface pixels, which must lose no fragment along the box's edges, 1:1 and scaled
    // (each fragment reads its nearest pixel); an image without any surface draws nothing.
    SynthParams& q = scenes[0].Vol->Params;
    q.Border = 0;
    q.XMax = 0.45;
    q.YMax = 0.3;
    display->LinearInterpolationOff();
    for (int reduce : { 1, 3, 7 })
    {
      scenes[0].Vol->Reduce = reduce;
      VerifySingle(rw, scenes, false, "patch 1/" + std::to_string(reduce) + " nearest", false);
    }
    display->LinearInterpolationOn();
    scenes[0].Vol->Reduce = 2;
    VerifySingle(rw, scenes, true, "patch 1/2 linear", false);
    q.XMax = 0;
    VerifySingle(rw, scenes, true, "no surface at all", false);
    q = SynthParams();
    scenes[0].Vol->Reduce = 1;
  }

  // 5. No multisampling; the volume is a bare prop rendering in the volumetric pass.
  {
    vtkNew<vtkRenderWindow> rw;
    rw->SetMultiSamples(0);
    rw->SetSize(240, 180);
    vtkNew<vtkAttributedVolumeDisplay> display;
    const double full[4] = { 0, 0, 1, 1 };
    std::vector<Scene> scenes{ MakeScene("full", full, bg, display) };
    rw->AddRenderer(scenes[0].Ren);
    VerifySingle(rw, scenes, true, "no MSAA 1:1");
    scenes[0].Vol->Reduce = 2;
    VerifySingle(rw, scenes, true, "no MSAA 1/2 linear");
  }

  // 6. Several renderers in one window: two with volumes (sharing one display object, at
  //    different viewport and image sizes) and two empty ones; every composite must stay in
  //    its own viewport.
  {
    vtkNew<vtkRenderWindow> rw;
    rw->SetSize(320, 200);
    vtkNew<vtkAttributedVolumeDisplay> display;
    const double left[4] = { 0.0, 0.0, 0.5, 1.0 };
    const double right[4] = { 0.5, 0.25, 1.0, 0.75 };
    const double bottom[4] = { 0.5, 0.0, 1.0, 0.25 };
    const double top[4] = { 0.5, 0.75, 1.0, 1.0 };
    const double bg2[3] = { 0.3, 0.1, 0.1 };
    const double bg3[3] = { 0.0, 0.3, 0.3 };
    std::vector<Scene> scenes{ MakeScene("left", left, bg, display, Kind::Volume),
      MakeScene("right", right, bg2, display),
      MakeScene("bottom", bottom, bg3, display, Kind::Empty),
      MakeScene("top", top, bg3, display, Kind::Empty) };
    scenes[1].Vol->Reduce = 2;
    scenes[1].Vol->Params.Phase = 1;
    for (Scene& s : scenes)
    {
      rw->AddRenderer(s.Ren);
    }
    for (int frame = 0; frame < 3; ++frame)
    {
      // The third frame: the right viewport (away from the window's origin) shows a surface
      // in a part of its image only, so Draw's scissor box lies inside the viewport.
      const bool partial = frame == 2;
      if (partial)
      {
        SynthParams& q = scenes[1].Vol->Params;
        q.Border = 0;
        q.XMax = 0.5;
        q.YMax = 0.35;
      }
      const std::string label = "viewports frame " + std::to_string(frame + 1);
      Frame ref, out;
      RenderPair(rw, scenes, ref, out);
      CheckFrameSize(out, rw, label);
      std::vector<char> covered(static_cast<size_t>(out.W) * out.H, 0);
      for (int k = 0; k < 2; ++k)
      {
        const Counts n = VerifyScene(scenes[k], true, ref, out, covered, label);
        Check(n.Bad == 0, label + " " + scenes[k].Name + ": wrong pixels");
        Check((n.Border > 50 || (partial && k == 1)) && n.Front > 20 && n.Behind > 20,
          label + " " + scenes[k].Name + ": too few pixels checked");
      }
      VerifyUncovered(ref, out, covered, label);
      scenes[0].Vol->Params.Phase = 2;
    }
  }

  // 7. Tiled rendering: vtkWindowToImageFilter with SetScale(2) renders the window as 2x2 tiles
  //    (vtkRenderWindow::SetTileScale/SetTileViewport, cameras re-centred per tile), so in each
  //    tile a renderer's GetTiledSizeAndOrigin() is the part of its viewport inside the tile,
  //    and a renderer may be cut by tile borders. The composite must match a direct render at
  //    the large size. (No depth-0 frame here: it would outline every tile.)
  {
    auto build =
      [&](vtkRenderWindow* rw, vtkAttributedVolumeDisplay* display, std::vector<Scene>& scenes)
    {
      const double left[4] = { 0.0, 0.0, 0.5, 1.0 };
      const double right[4] = { 0.5, 0.25, 1.0, 0.75 };
      const double bg2[3] = { 0.3, 0.1, 0.1 };
      const double bg3[3] = { 0.0, 0.3, 0.3 };
      const double all[4] = { 0.0, 0.0, 1.0, 1.0 };
      // Window pixels outside every renderer are not cleared between tiles: cover them.
      Scene back = MakeScene("back", all, bg3, display, Kind::Empty);
      rw->AddRenderer(back.Ren);
      scenes.push_back(MakeScene("left", left, bg, display, Kind::Volume));
      scenes.push_back(MakeScene("right", right, bg2, display, Kind::Prop));
      for (Scene& sc : scenes)
      {
        sc.Vol->Params.Border = 0;
        rw->AddRenderer(sc.Ren);
      }
      rw->SetMultiSamples(0);
    };
    vtkNew<vtkAttributedVolumeDisplay> display;
    vtkNew<vtkRenderWindow> small;
    std::vector<Scene> tiledScenes;
    build(small, display, tiledScenes);
    small->SetSize(240, 180);
    small->Render();
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(small);
    grab->SetScale(2);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkImageData* img = grab->GetOutput();
    int dims[3];
    img->GetDimensions(dims);
    int tiledRenders = 0;
    for (Scene& sc : tiledScenes)
    {
      tiledRenders += sc.Vol->Renders;
      for (const std::string& e : sc.Vol->StateErrors)
      {
        Fail("tiled [" + sc.Name + "] GL state: " + e);
      }
    }

    vtkNew<vtkAttributedVolumeDisplay> display2;
    vtkNew<vtkRenderWindow> big;
    std::vector<Scene> directScenes;
    build(big, display2, directScenes);
    big->SetSize(480, 360);
    big->Render();
    const Frame out = Capture(big);
    Check(dims[0] == out.W && dims[1] == out.H, "tiled: image size");
    int differ = 0, count = 0;
    if (dims[0] == out.W && dims[1] == out.H && img->GetNumberOfScalarComponents() == 3)
    {
      const unsigned char* p = static_cast<unsigned char*>(img->GetScalarPointer());
      for (int k = 0; k < out.W * out.H; ++k, ++count)
      {
        for (int c = 0; c < 3; ++c)
        {
          if (p[3 * k + c] != out.RGBA[4 * k + c])
          {
            ++differ;
            break;
          }
        }
      }
    }
    std::printf("tiled: %d volume renders, %d of %d pixels differ from the direct render\n",
      tiledRenders,
      differ,
      count);
    Check(tiledRenders >= 4, "tiled: too few volume renders");
    Check(count > 0 && differ == 0, "tiled: the tiled image differs from the direct render");
  }

  if (Failures)
  {
    std::printf("TestAttributedVolumeDisplay: %d failure(s)\n", Failures);
    return EXIT_FAILURE;
  }
  std::printf("TestAttributedVolumeDisplay: all checks passed\n");
  return EXIT_SUCCESS;
}
