// TestAttributedObjectTable: a setter given the value a property already has changes neither
// modification time (a mapper would otherwise rebuild for nothing), a new value changes them as
// documented; PrintSelf prints every member of an entry; the colour ellipsoid without axes.
#include "vtkAttributedObjectTable.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkNew.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "avolCheck.h"

namespace
{

/// Counts the errors of the table (and keeps them off the output window).
class Errors : public vtkCommand
{
public:
  static Errors* New() { return new Errors; }
  void Execute(vtkObject*, unsigned long, void*) override { ++this->Count; }
  int Count = 0;
};

/// Calls `set` twice: the first call (a new value) must change the MTime (and the
/// classification MTime if `classification`), the second (the same value) neither.
template <typename Set>
void ExpectModifiedOnce(vtkAttributedObjectTable* table, const char* what, bool classification,
  Set set)
{
  const vtkMTimeType m0 = table->GetMTime(), c0 = table->GetClassificationMTime();
  set();
  const vtkMTimeType m1 = table->GetMTime(), c1 = table->GetClassificationMTime();
  if (!(m1 > m0) || (c1 > c0) != classification)
  {
    std::cerr << what << ": a new value changed MTime " << m0 << " -> " << m1
              << ", classification MTime " << c0 << " -> " << c1 << std::endl;
    ++failures;
  }
  set();
  if (table->GetMTime() != m1 || table->GetClassificationMTime() != c1)
  {
    std::cerr << what << ": the same value again changed MTime " << m1 << " -> "
              << table->GetMTime() << ", classification MTime " << c1 << " -> "
              << table->GetClassificationMTime() << std::endl;
    ++failures;
  }
}

void TestModifiedTimes()
{
  vtkNew<vtkAttributedObjectTable> t;
  vtkNew<Errors> errors;
  t->AddObserver(vtkCommand::ErrorEvent, errors);
  t->SetObject(1, "one", 10, 20, 0.5, 0.5, 0.5);

  ExpectModifiedOnce(t, "SetName", false, [&] { t->SetName(1, "renamed"); });
  ExpectModifiedOnce(t, "SetName(nullptr)", false, [&] { t->SetName(1, nullptr); });
  ExpectModifiedOnce(t, "SetColor", false, [&] { t->SetColor(1, 0.25, 0.5, 0.75); });
  ExpectModifiedOnce(t, "SetOpacity", false, [&] { t->SetOpacity(1, 0.5); });
  ExpectModifiedOnce(t, "SetOpacity(0)", true, [&] { t->SetOpacity(1, 0); });
  ExpectModifiedOnce(t, "SetMaterial", false, [&] { t->SetMaterial(1, 0.2, 0.7, 0.4, 20); });
  ExpectModifiedOnce(t, "SetRange", true, [&] { t->SetRange(1, 11, 21); });
  ExpectModifiedOnce(t, "SetVisibility", true, [&] { t->SetVisibility(1, false); });
  ExpectModifiedOnce(t, "SetManual", true, [&] { t->SetManual(1, true); });
  ExpectModifiedOnce(t, "SetClassificationVolume", true, [&] { t->SetClassificationVolume(1, 2); });
  const double centre[3] = { 100, 50, 25 }, radii[3] = { 10, 20, 30 };
  ExpectModifiedOnce(t, "SetColorEllipsoid", true, [&] { t->SetColorEllipsoid(1, centre, radii); });
  // The same ellipsoid with explicit R, G, B axes (or nullptr) is no change either.
  const double rgb[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  const vtkMTimeType m = t->GetMTime();
  t->SetColorEllipsoid(1, centre, radii, rgb);
  t->SetColorEllipsoid(1, centre, radii, nullptr);
  CHECK(t->GetMTime() == m && t->GetColorClassified(1));
  ExpectModifiedOnce(t, "ClearColorEllipsoid", true, [&] { t->ClearColorEllipsoid(1); });
  CHECK(!t->GetColorClassified(1));
  CHECK(errors->Count == 0);

  // The overload without axes is the R, G, B axes: the same as nullptr, on another label.
  t->SetObject(2, "two", 0, 1, 1, 1, 1);
  t->SetColorEllipsoid(2, centre, radii, nullptr);
  t->SetColorEllipsoid(1, centre, radii);
  CHECK(t->GetColorClassified(1) && t->GetColorClassified(2));
  const vtkAttributedObjectTable::Entry* e1 = t->GetEntry(t->FindObject(1));
  const vtkAttributedObjectTable::Entry* e2 = t->GetEntry(t->FindObject(2));
  for (int k = 0; k < 9; ++k)
  {
    CHECK(e1->ColorMetric[k] == e2->ColorMetric[k]);
  }
  CHECK(e1->ColorMetric[0] == 0.1 && e1->ColorMetric[4] == 0.05 && e1->ColorMetric[1] == 0);
  // ... and still refuses bad radii (the table unchanged).
  const double bad[3] = { 10, -1, 30 };
  const vtkMTimeType before = t->GetMTime();
  t->SetColorEllipsoid(2, centre, bad);
  CHECK(errors->Count == 1 && t->GetMTime() == before);
  // So are radii whose inverse a float does not hold (the kernels' metric was infinite: not
  // even the centre's colour classified); 1e-30 is kept.
  const double tiny[3] = { 10, 1e-100, 30 }, small[3] = { 1e-30, 10, 10 };
  t->SetColorEllipsoid(2, centre, tiny);
  CHECK(errors->Count == 2 && t->GetMTime() == before);
  t->SetColorEllipsoid(2, centre, small);
  CHECK(errors->Count == 2 && t->GetMTime() > before && t->GetColorClassified(2) &&
    std::fabs(t->GetEntry(t->FindObject(2))->ColorMetric[0] - 1e30) < 1e18);
  t->SetColorEllipsoid(2, centre, radii);
  const vtkMTimeType kept = t->GetMTime();
  // Colours are in [0, 1]: a colour table's 0-255 values are refused (they made the object
  // white), by SetColor and by SetObject, and leave the table as it was.
  double rgb0[3], rgb1[3];
  t->GetColor(2, rgb0);
  t->SetColor(2, 255, 0, 0);
  t->SetColor(2, 0.5, -0.1, 0);
  CHECK(t->SetObject(3, "bytes", 0, 1, 200, 100, 50) == -1 && !t->HasLabel(3));
  t->GetColor(2, rgb1);
  CHECK(errors->Count == 5 && t->GetMTime() == kept && std::equal(rgb0, rgb0 + 3, rgb1));
  t->SetColor(2, 1, 0, 1); // the bounds themselves are colours
  CHECK(errors->Count == 5);
  // Classification volumes the mapper does not have (0..3) are refused when set, not at the
  // first frame.
  const vtkMTimeType unchanged = t->GetMTime();
  t->SetClassificationVolume(2, 4);
  t->SetClassificationVolume(2, -1);
  CHECK(errors->Count == 7 && t->GetMTime() == unchanged && t->GetClassificationVolume(2) == 0);
  // DeepCopy of nothing: an error, the table unchanged (it was silent).
  t->DeepCopy(nullptr);
  CHECK(errors->Count == 8 && t->GetMTime() == unchanged && t->GetNumberOfObjects() == 2);
}

/// SetManualObject announces the object whole: the one ModifiedEvent it fires sees it manual
/// (it fired from within SetObject before the flag was set, for a threshold object of range
/// [0, 0]: an observer that re-rendered or copied the table then missed it).
void TestManualObjectEvent()
{
  vtkNew<vtkAttributedObjectTable> t;
  t->SetObject(1, "threshold", 10, 20, 0.5, 0.5, 0.5);
  int events = 0;
  bool manualSeen = false;
  vtkNew<vtkCallbackCommand> observer;
  struct Seen
  {
    vtkAttributedObjectTable* Table;
    int* Events;
    bool* Manual;
    vtkIdType Label;
  } seen{ t, &events, &manualSeen, 2 };
  observer->SetClientData(&seen);
  observer->SetCallback([](vtkObject*, unsigned long, void* data, void*) {
    Seen* s = static_cast<Seen*>(data);
    ++*s->Events;
    *s->Manual = s->Table->HasLabel(s->Label) && s->Table->GetManual(s->Label);
  });
  t->AddObserver(vtkCommand::ModifiedEvent, observer);
  const vtkMTimeType c0 = t->GetClassificationMTime();
  CHECK(t->SetManualObject(2, "hand-made", 1, 0, 0) == 1);
  CHECK(events == 1 && manualSeen && t->GetClassificationMTime() > c0);
  // A threshold object made manual in its place, the same way.
  events = 0;
  seen.Label = 1;
  CHECK(t->SetManualObject(1, "now manual", 0, 1, 0) == 0);
  CHECK(events == 1 && manualSeen && t->GetManual(1));
  // And SetObject makes it a threshold object again, in its one event.
  events = 0;
  CHECK(t->SetObject(1, "threshold again", 10, 20, 0.5, 0.5, 0.5) == 0);
  CHECK(events == 1 && !manualSeen && !t->GetManual(1));
}

void TestPrintSelf()
{
  vtkNew<vtkAttributedObjectTable> t;
  t->SetObject(1, "threshold", 12.5, 250.25, 0.125, 0.25, 0.375);
  t->SetClassificationVolume(1, 3);
  t->SetMaterial(1, 0.0625, 0.8125, 0.4375, 17.5);
  t->SetOpacity(1, 0.625);
  t->SetManualObject(2, "hand-made", 1, 0, 0);
  t->SetRange(2, 33.75, 44.5); // kept for when the manual flag goes
  t->SetVisibility(2, false);
  t->SetObject(3, "by colour", 0, 1, 0, 1, 0);
  const double centre[3] = { 200, 100, 50 }, radii[3] = { 4, 8, 16 };
  t->SetColorEllipsoid(3, centre, radii);
  std::ostringstream os;
  t->Print(os);
  const std::string s = os.str();
  const char* expected[] = { "NumberOfObjects: 3", "1 \"threshold\"", "range [12.5, 250.25]",
    "on volume 3", "colour (0.125, 0.25, 0.375)", "opacity 0.625", "ambient 0.0625",
    "diffuse 0.8125", "specular 0.4375", "power 17.5", "2 \"hand-made\" manual",
    "range [33.75, 44.5]", "hidden", "3 \"by colour\" colour-classified",
    "RGB ellipsoid around (200, 100, 50)", "metric (0.25, 0, 0; 0, 0.125, 0; 0, 0, 0.0625)",
    "ClassificationMTime" };
  for (const char* x : expected)
  {
    if (s.find(x) == std::string::npos)
    {
      std::cerr << "PrintSelf lacks \"" << x << "\" in:\n" << s << std::endl;
      ++failures;
    }
  }
}
} // namespace

int TestAttributedObjectTable(int, char*[])
{
  TestModifiedTimes();
  TestManualObjectEvent();
  TestPrintSelf();
  if (failures)
  {
    std::cerr << failures << " check(s) failed" << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
