// ManifoldRepair::Run (ManifoldRepair.h): a queue of vertices (ProcessQueue, ProcessVertex): a
// pinched one is repaired locally by the cheapest relabelling of cells in its star
// (RepairLocally, KeepAndFill, AddRemoval, RelabelCost), by the fallbacks Settle and Clear
// (ManifoldFallback.cxx) once MaximumRepairVisits is spent; a site left without a tet by the vote
// gets a cell back or is abandoned (Rescue), one stranded by a repair is left out (Apply). Then
// the flat boundary cells are peeled (PeelBoundarySlivers) and the pits filled (PitFill.cxx).
#include "Dual/ManifoldRepair.h"

#include "Common/TetQuality.h"

#include <algorithm>

namespace voxeltet
{
namespace dual
{
namespace
{
// Each earlier change of a cell makes changing it again dearer by this many voxels: two
// neighbouring repairs that undo each other settle on another option instead of cycling.
constexpr double RepeatPenalty = 1.0;
// A rescue may put at most this fraction of the site's cluster voxels of other labels into its
// material: rescues alone cannot take a label past 1.5 times its voxel volume (the warning).
// It is also what a site is worth to the local repairs (SiteWorth, AddRemoval).
constexpr double RescueAllowance = 0.5;
// An option after which the star is still pinched MaximumLookAhead repairs later comes last.
constexpr double UnfinishedPenalty = 1e9;
constexpr int MaximumLookAhead = 4;
} // namespace

ManifoldRepair::ManifoldRepair(const CellComplex& complex,
  const CellCoverage& coverage,
  const std::vector<std::int32_t>& siteMaterial,
  const std::vector<double>& siteVoxels,
  int maximumVisits,
  std::vector<std::int32_t>& labels)
  : Complex(complex)
  , Coverage(coverage)
  , SiteMaterial(siteMaterial)
  , SiteVoxels(siteVoxels)
  , MaximumVisits(maximumVisits)
  , Labels(labels)
{
}

RepairOutcome ManifoldRepair::Run(const ProgressRange& progress, RepairCounts& counts)
{
  const int nv = Complex.NumberOfVertices();
  Usage.assign(nv, 0);
  for (int c = 0; c < Complex.NumberOfCells(); ++c)
  {
    for (int v : Complex.Cells[c])
    {
      if (v >= 0 && Labels[c] >= 0)
      {
        ++Usage[v];
      }
    }
  }
  Visits.assign(nv, 0);
  TimesChanged.assign(Complex.NumberOfCells(), 0);
  Frozen.assign(Complex.NumberOfCells(), 0);
  Queued.assign(nv, 0);
  Abandoned.assign(nv, 0);
  for (int v = 0; v < nv; ++v)
  {
    Enqueue(v);
  }
  // Two rounds: the queue empties only when every vertex was good after its last change; the
  // verification pass is the independent check, and sends any survivor to the last resort.
  for (int round = 0; round < 2; ++round)
  {
    if (!ProcessQueue(progress, counts))
    {
      return RepairOutcome::Aborted;
    }
    for (int v = 0; v < nv; ++v)
    {
      if (!IsVertexGood(v))
      {
        RemovalOnly = true;
        Enqueue(v);
      }
    }
    if (Queue.empty())
    {
      return RepairOutcome::Done;
    }
  }
  return RepairOutcome::Failed;
}

bool ManifoldRepair::IsPeelable(int cell,
  double maximumAngle,
  const std::vector<char>& onBackground) const
{
  if (Labels[cell] < 0 || Complex.IsInfinite(cell) ||
      Coverage.CountOf(cell, Labels[cell]) > Coverage.CountOf(cell, Outside))
  {
    return false;
  }
  const auto& v = Complex.Cells[cell];
  if (std::any_of(v.begin(), v.end(), [&onBackground](int u) { return !onBackground[u]; }))
  {
    return false; // it would open a pit (FillPits)
  }
  const auto& nb = Complex.Neighbors[cell];
  if (std::none_of(nb.begin(), nb.end(), [this](int n) { return Labels[n] < 0; }))
  {
    return false; // not on the domain boundary
  }
  const auto& p = Complex.Points;
  return ComputeQualities(p[v[0]], p[v[1]], p[v[2]], p[v[3]]).MinDihedral < maximumAngle;
}

// A peel only changes the stars of the tet's 4 vertices: testing them decides; a refused peel
// is undone at once. Peeling exposes the tets behind, which are tried in turn.
std::size_t ManifoldRepair::PeelBoundarySlivers(double maximumAngle,
  const std::vector<char>& onBackground)
{
  std::size_t peeled = 0;
  std::deque<int> candidates;
  for (int c = 0; c < Complex.NumberOfCells(); ++c)
  {
    if (IsPeelable(c, maximumAngle, onBackground))
    {
      candidates.push_back(c);
    }
  }
  while (!candidates.empty())
  {
    const int c = candidates.front();
    candidates.pop_front();
    if (!IsPeelable(c, maximumAngle, onBackground))
    {
      continue;
    }
    const std::int32_t old = Labels[c];
    Labels[c] = Outside;
    for (int u : Complex.Cells[c])
    {
      --Usage[u];
    }
    const auto& v = Complex.Cells[c];
    if (std::all_of(v.begin(), v.end(), [this](int u) { return Usage[u] > 0 && IsVertexGood(u); }))
    {
      ++peeled;
      for (int n : Complex.Neighbors[c])
      {
        candidates.push_back(n);
      }
      continue;
    }
    Labels[c] = old;
    for (int u : Complex.Cells[c])
    {
      ++Usage[u];
    }
  }
  Queue.clear();
  std::fill(Queued.begin(), Queued.end(), 0);
  return peeled;
}

void ManifoldRepair::Enqueue(int v)
{
  if (v >= 0 && !Queued[v])
  {
    Queued[v] = 1;
    Queue.push_back(v);
  }
}

bool ManifoldRepair::ProcessQueue(const ProgressRange& progress, RepairCounts& counts)
{
  std::size_t processed = 0;
  while (!Queue.empty())
  {
    const int v = Queue.front();
    Queue.pop_front();
    Queued[v] = 0;
    ProcessVertex(v, counts);
    if (++processed % 8192 == 0)
    {
      const double done = static_cast<double>(processed) / (processed + Queue.size());
      progress.Report(done, "Repairing material boundaries");
      if (progress.ShouldStop())
      {
        return false;
      }
    }
  }
  return true;
}

void ManifoldRepair::BuildStar(int v, Star& star) const
{
  const auto first = Complex.StarCells.begin() + Complex.StarOffsets[v];
  const auto last = Complex.StarCells.begin() + Complex.StarOffsets[v + 1];
  star.Cells.assign(first, last);
  star.Adj.resize(star.Cells.size());
  star.Labels.resize(star.Cells.size());
  for (std::size_t s = 0; s < star.Cells.size(); ++s)
  {
    const int c = star.Cells[s];
    star.Labels[s] = Labels[c];
    int n = 0;
    for (int i = 0; i < 4; ++i)
    {
      if (Complex.Cells[c][i] != v)
      {
        // The face opposite slot i holds v, so the neighbour is in the star too.
        const int other = Complex.Neighbors[c][i];
        star.Adj[s][n++] = static_cast<int>(
          std::lower_bound(star.Cells.begin(), star.Cells.end(), other) - star.Cells.begin());
      }
    }
  }
}

int ManifoldRepair::Components(const Star& star,
  const std::vector<char>& inSet,
  std::vector<int>& comp) const
{
  const int n = static_cast<int>(star.Cells.size());
  comp.assign(n, -1);
  int count = 0;
  std::vector<int> stack;
  for (int s = 0; s < n; ++s)
  {
    if (!inSet[s] || comp[s] >= 0)
    {
      continue;
    }
    comp[s] = count;
    stack.assign(1, s);
    while (!stack.empty())
    {
      const int a = stack.back();
      stack.pop_back();
      for (int b : star.Adj[a])
      {
        if (inSet[b] && comp[b] < 0)
        {
          comp[b] = count;
          stack.push_back(b);
        }
      }
    }
    ++count;
  }
  return count;
}

bool ManifoldRepair::IsManifold(const Star& star, std::int32_t m) const
{
  const std::size_t n = star.Cells.size();
  std::vector<char> inM(n), inRest(n);
  for (std::size_t s = 0; s < n; ++s)
  {
    inM[s] = star.Labels[s] == m;
    inRest[s] = !inM[s];
  }
  std::vector<int> comp;
  return Components(star, inM, comp) <= 1 && Components(star, inRest, comp) <= 1;
}

std::int32_t ManifoldRepair::FirstPinchedMaterial(const Star& star) const
{
  std::vector<std::int32_t> materials;
  for (std::int32_t label : star.Labels)
  {
    if (label >= 0)
    {
      materials.push_back(label);
    }
  }
  std::sort(materials.begin(), materials.end());
  materials.erase(std::unique(materials.begin(), materials.end()), materials.end());
  for (std::int32_t m : materials)
  {
    if (!IsManifold(star, m))
    {
      return m;
    }
  }
  return Outside;
}

bool ManifoldRepair::HasUniformStar(int v) const
{
  std::int32_t label = Outside - 1;
  for (int k = Complex.StarOffsets[v]; k < Complex.StarOffsets[v + 1]; ++k)
  {
    const int c = Complex.StarCells[k];
    if (Complex.IsInfinite(c))
    {
      continue;
    }
    if (label != Labels[c] && label != Outside - 1)
    {
      return false;
    }
    label = Labels[c];
  }
  return true;
}

bool ManifoldRepair::IsVertexGood(int v)
{
  if (Usage[v] == 0)
  {
    // Left out of the mesh (abandoned, or in the last resort); else it must be rescued.
    return RemovalOnly || Abandoned[v];
  }
  if (HasUniformStar(v))
  {
    return true;
  }
  Star star;
  BuildStar(v, star);
  return FirstPinchedMaterial(star) == Outside;
}

void ManifoldRepair::ProcessVertex(int v, RepairCounts& counts)
{
  Star star;
  for (;;)
  {
    if (Usage[v] == 0)
    {
      if (RemovalOnly || Abandoned[v])
      {
        return; // the site is left out of the mesh
      }
      Rescue(v, counts);
      if (Abandoned[v])
      {
        return;
      }
    }
    if (HasUniformStar(v))
    {
      return; // one material around v (the finite star is a ball): nothing to test
    }
    BuildStar(v, star);
    const std::int32_t pinched = FirstPinchedMaterial(star);
    if (pinched == Outside)
    {
      return;
    }
    if (RemovalOnly)
    {
      Clear(star, pinched, counts);
    }
    else if (Visits[v] >= MaximumVisits)
    {
      // The local repairs here keep undoing each other: settle the star once, at the least
      // voxel cost, and freeze what changed (each settlement freezes a cell: they terminate).
      RemovalOnly = !Settle(star, pinched, counts);
    }
    else
    {
      RepairLocally(star, pinched, counts);
      ++Visits[v];
    }
  }
}

// A site whose cells were all background gets the cell of its star that costs the fewest
// voxels to give to its cluster's material (paper: every site is a vertex), the smallest such
// cell on a tie: a flat cell on the boundary rather than one reaching into the background. When
// even that cell holds more voxels of other labels (background included) than half the site's
// cluster (RescueAllowance), giving it would grow the material beyond what the site stands for (a
// 1-voxel sheet whose sites are all on its mid-plane has only tets spanning the background): the
// site is abandoned, left out of the mesh (counted and named in a warning).
void ManifoldRepair::Rescue(int v, RepairCounts& counts)
{
  const std::int32_t material = SiteMaterial[v];
  int best = -1;
  double bestCost = 0, bestVolume = 0;
  for (int k = Complex.StarOffsets[v]; k < Complex.StarOffsets[v + 1]; ++k)
  {
    const int c = Complex.StarCells[k];
    if (Complex.IsInfinite(c))
    {
      continue;
    }
    const double cost = RelabelCost(c, Labels[c], material);
    const auto& t = Complex.Cells[c];
    const auto& p = Complex.Points;
    const double volume = SignedVolume(p[t[0]], p[t[1]], p[t[2]], p[t[3]]);
    if (best < 0 || cost < bestCost || (cost == bestCost && volume < bestVolume))
    {
      best = c;
      bestCost = cost;
      bestVolume = volume;
    }
  }
  if (best < 0)
  {
    return; // no finite cell: impossible in a 3D triangulation; the verification reports it
  }
  if (bestCost > SiteWorth(v))
  {
    Abandoned[v] = 1;
    ++counts.AbandonedSites;
    return;
  }
  Apply({ { best, material } }, counts);
  ++counts.RescuedSites;
}

// Least-cost relabelling of the star that makes m a disk at v: keep one component of m (or the
// whole finite star, or nothing) and fill every other piece of the rest but one. An option is
// priced with what it costs to make the whole star good afterwards (FinishCost), not only m.
void ManifoldRepair::RepairLocally(const Star& star, std::int32_t m, RepairCounts& counts)
{
  std::vector<Option> options = CandidateOptions(star, m);
  const Option* best = nullptr;
  for (Option& o : options)
  {
    if (o.Changes.empty())
    {
      continue;
    }
    o.Cost += FinishCost(After(star, o), MaximumLookAhead);
    if (!best || o.Cost < best->Cost)
    {
      best = &o;
    }
  }
  // Filling the finite star is always feasible and changes something at a pinched vertex; the
  // test only guards the invariant.
  if (!best)
  {
    RemovalOnly = true;
    return;
  }
  Apply(best->Changes, counts);
  ++counts.LocalRepairs;
}

std::vector<ManifoldRepair::Option> ManifoldRepair::CandidateOptions(const Star& star,
  std::int32_t m)
{
  const std::size_t n = star.Cells.size();
  std::vector<char> inM(n), finite(n), none(n, 0);
  for (std::size_t s = 0; s < n; ++s)
  {
    inM[s] = star.Labels[s] == m;
    finite[s] = !Complex.IsInfinite(star.Cells[s]);
  }
  std::vector<int> comp;
  const int k = Components(star, inM, comp);
  std::vector<Option> options;
  for (int K = 0; K < k; ++K)
  {
    std::vector<char> keep(n);
    for (std::size_t s = 0; s < n; ++s)
    {
      keep[s] = comp[s] == K;
    }
    options.push_back(KeepAndFill(star, m, keep));
  }
  options.push_back(KeepAndFill(star, m, finite));
  options.push_back(KeepAndFill(star, m, none));
  return options;
}

ManifoldRepair::Star ManifoldRepair::After(const Star& star, const Option& option)
{
  Star after = star;
  for (const Change& ch : option.Changes)
  {
    const auto at = std::lower_bound(after.Cells.begin(), after.Cells.end(), ch.Cell);
    after.Labels[at - after.Cells.begin()] = ch.Label;
  }
  return after;
}

// The voxels it costs to make every material manifold at the star's vertex: the repairs that the
// loop of ProcessVertex would make next, each the cheapest for the first pinched material, up
// to `steps` of them (UnfinishedPenalty when the star is still pinched then). A flat penalty for
// any material left pinched made filling the whole finite star (a uniform star, never pinched)
// win at a junction of several pinched materials, whatever it cost: on JHU 2 mm at N 5000 one
// site of a 113-voxel label took 62 cells over the background, 3346 voxels.
double ManifoldRepair::FinishCost(Star star, int steps)
{
  double cost = 0;
  for (int step = 0;; ++step)
  {
    const std::int32_t pinched = FirstPinchedMaterial(star);
    if (pinched == Outside)
    {
      return cost;
    }
    if (step == steps)
    {
      return cost + UnfinishedPenalty;
    }
    const std::vector<Option> options = CandidateOptions(star, pinched);
    const Option* best = nullptr;
    for (const Option& o : options)
    {
      if (!o.Changes.empty() && (!best || o.Cost < best->Cost))
      {
        best = &o;
      }
    }
    if (!best)
    {
      return cost + UnfinishedPenalty;
    }
    cost += best->Cost;
    star = After(star, *best);
  }
}

ManifoldRepair::Option ManifoldRepair::KeepAndFill(const Star& star,
  std::int32_t m,
  const std::vector<char>& keep)
{
  const std::size_t n = star.Cells.size();
  std::vector<char> rest(n);
  for (std::size_t s = 0; s < n; ++s)
  {
    rest[s] = !keep[s];
  }
  std::vector<int> comp;
  const int r = Components(star, rest, comp);
  // The piece of the rest left unfilled: the one with infinite cells, else the dearest to fill.
  std::vector<double> saving(r, 0.0);
  std::vector<char> infinite(r, 0);
  for (std::size_t s = 0; s < n; ++s)
  {
    const int c = star.Cells[s];
    if (comp[s] < 0)
    {
      continue;
    }
    infinite[comp[s]] |= Complex.IsInfinite(c) ? 1 : 0;
    saving[comp[s]] += star.Labels[s] == m ? -RelabelCost(c, m, AlternativeLabel(c, m, true))
                                           : RelabelCost(c, star.Labels[s], m);
  }
  int unfilled =
    static_cast<int>(std::find(infinite.begin(), infinite.end(), 1) - infinite.begin());
  if (unfilled == r)
  {
    unfilled = static_cast<int>(std::max_element(saving.begin(), saving.end()) - saving.begin());
  }
  Option option;
  std::vector<std::pair<int, int>> lost; // vertex, cells it would lose to the background
  for (std::size_t s = 0; s < n; ++s)
  {
    const int c = star.Cells[s];
    const bool inM = keep[s] || comp[s] != unfilled;
    if (inM && star.Labels[s] != m)
    {
      option.Changes.push_back({ c, m });
      option.Cost += RelabelCost(c, star.Labels[s], m);
    }
    else if (!inM && star.Labels[s] == m)
    {
      AddRemoval(option, c, m, lost);
    }
  }
  return option;
}

// Dropping a cell of m to the background may leave one of its vertices without a labelled cell.
// Such a site is worth SiteWorth voxels (what a rescue may spend on it): the cell goes to another
// material when that costs less than the background plus the worth of the sites it strands,
// else it goes to the background and the sites it strands are left out (Apply). Before, a site
// could never be stranded here, so a 1-voxel sheet's rescued sites made the repairs fill the
// background around them (fuzz seed 1 volume 1827: the sheet's label at 2.3x its voxels).
void ManifoldRepair::AddRemoval(Option& option,
  int cell,
  std::int32_t m,
  std::vector<std::pair<int, int>>& lost)
{
  auto lostOf = [&lost](int u)
  {
    auto it = std::find_if(
      lost.begin(), lost.end(), [u](const std::pair<int, int>& e) { return e.first == u; });
    if (it == lost.end())
    {
      lost.push_back({ u, 0 });
      return &lost.back().second;
    }
    return &it->second;
  };
  std::int32_t alternative = AlternativeLabel(cell, m, true);
  double stranded = 0; // worth of the sites the cell's removal would leave without a cell
  for (int u : Complex.Cells[cell])
  {
    stranded += Usage[u] - *lostOf(u) == 1 ? SiteWorth(u) : 0.0; // its last cell
  }
  if (alternative < 0 && stranded > 0)
  {
    const std::int32_t keeper = AlternativeLabel(cell, m, false);
    if (keeper >= 0 && RelabelCost(cell, m, keeper) <= RelabelCost(cell, m, Outside) + stranded)
    {
      alternative = keeper;
    }
  }
  if (alternative < 0)
  {
    option.Cost += stranded;
    for (int u : Complex.Cells[cell])
    {
      ++*lostOf(u);
    }
  }
  option.Changes.push_back({ cell, alternative });
  option.Cost += RelabelCost(cell, m, alternative);
}

// The best other label for a cell leaving m: most covered voxels, then most face neighbours.
// Outside (-1) means the background, or "none" when allowOutside is false.
std::int32_t ManifoldRepair::AlternativeLabel(int cell, std::int32_t m, bool allowOutside) const
{
  std::vector<std::pair<std::int32_t, long long>> score; // label, 8 * voxels + neighbours
  auto add = [&score, m](std::int32_t label, long long value)
  {
    if (label == m)
    {
      return;
    }
    for (auto& e : score)
    {
      if (e.first == label)
      {
        e.second += value;
        return;
      }
    }
    score.push_back({ label, value });
  };
  if (allowOutside)
  {
    add(Outside, 0);
  }
  for (const LabelCount& lc : Coverage.Histograms[cell])
  {
    if (allowOutside || lc.Label >= 0)
    {
      add(lc.Label, 8LL * lc.Count);
    }
  }
  for (int nb : Complex.Neighbors[cell])
  {
    if (allowOutside || Labels[nb] >= 0)
    {
      add(Labels[nb], 1);
    }
  }
  std::int32_t best = Outside;
  long long bestScore = -1;
  for (const auto& e : score)
  {
    if (e.second > bestScore || (e.second == bestScore && e.first < best))
    {
      best = e.first;
      bestScore = e.second;
    }
  }
  return best;
}

double ManifoldRepair::SiteWorth(int v) const
{
  return std::max(1.0, RescueAllowance * SiteVoxels[v]);
}

double ManifoldRepair::RelabelCost(int cell, std::int32_t from, std::int32_t to) const
{
  return Coverage.CountOf(cell, from) - Coverage.CountOf(cell, to) + ChangePenalty +
         RepeatPenalty * TimesChanged[cell];
}

void ManifoldRepair::Apply(const std::vector<Change>& changes, RepairCounts& counts)
{
  for (const Change& ch : changes)
  {
    const std::int32_t old = Labels[ch.Cell];
    if (old == ch.Label)
    {
      continue;
    }
    for (int u : Complex.Cells[ch.Cell])
    {
      if (u >= 0)
      {
        Usage[u] += (ch.Label >= 0 ? 1 : 0) - (old >= 0 ? 1 : 0);
        if (Usage[u] == 0 && !RemovalOnly && !Abandoned[u])
        {
          // Stranded by a local repair that found the site not worth its cost: left out, not
          // rescued again (a rescue would start the same repairs over).
          Abandoned[u] = 1;
          ++counts.AbandonedSites;
        }
        Enqueue(u);
      }
    }
    Labels[ch.Cell] = ch.Label;
    ++TimesChanged[ch.Cell];
    ++counts.RelabelledTets;
  }
}
} // namespace dual
} // namespace voxeltet
