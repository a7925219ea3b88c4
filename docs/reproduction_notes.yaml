# Discussion of docs/reproduction.md, written after the sweeps had run.
# scripts/make_reproduction.py puts each entry under its section; every number in the
# report's tables and verdicts is computed from the sweeps, the prose here only reads them.

intro: |
  We re-ran the paper's study on our own model of the robot (docs/model.md) with the
  *thorough* search (`configs/sweep_paper.yaml`, docs/usage.md "The search"):
  generated starts screened on a coarse grid, the best refined, then continuation
  along the speed and a cross-mode pass that starts every case again from the other
  modes' optima. Every gait meets the validity rules A7 of docs/model.md: the swing
  foot lands, and stays above the ground on the dense verification grid.

  At every speed of the sweep its optimum is no higher than the atlas's lowest gait of
  that mode (the search solves the atlas's own points at their speed, docs/atlas.md;
  a test checks the stored summary against the shipped atlas). Each claim says whether
  its verdict depends on which optimum a search finds. Under the sweep's fixed gains
  (kp = 400, kd = 40, `armswing-verify`'s default until the gains were scaled to the
  step) held's short steps are not held by the loop (at 0.8 m/s its return map has a
  radius above 1); with gains scaled to the step's duration, now the default, the
  atlas's return maps (below) are all stable.

  The paper prints curves, not numbers, so the comparison is claim by claim. Values
  it leaves out are documented assumptions (docs/model.md, A1–A7), and the
  sensitivity sweeps at the end vary those that decide a claim. The summaries are in
  docs/data/; `make reproduction` re-runs the sweeps and regenerates this page.

claim1: |
  Above 0.5 m/s every search we ran found the same swing and bound optima, to a part
  in a thousand; below, the verdict depends on the search. At
  0.2 m/s each mode has a quick short step and a slow, longer one in which the swing
  foot skims the ground. The slow one is better in every mode, and the searches reach
  it from the atlas's points (the summary's `best_origin`). On it bound is *cheaper*
  than swing, the low-speed region the paper implies; on the quick steps the two are
  level.

claim2: |
  Above 0.2 m/s this does not depend on the search. The gap's size is set almost
  entirely by the bound ε on the arms' velocity relative to the trunk after impact
  (the paper's (20)): the impact changes the arms' rates unlike the trunk's, so
  ending it with nearly equal rates constrains the whole pre-impact state, and the
  legs pay. A search that misses the slow bound gait at 0.2 m/s finds held below
  bound there.

claim3: |
  With ε relaxed the gap narrows at the fastest speeds (below), but swing stays below
  held for every ε tried. At 0.2 m/s swing's quick optimum against held's slow one
  would turn the verdict; the cross-mode pass rules that out, since held's optimum
  keeps its arms within θ_max of the trunk and so is a feasible swing gait (the
  summary's `nesting` column checks this at every speed).

claim4: |
  In swing the shoulders' share grows with speed, then levels off. Held fails our
  rule: its share is largest at the slowest speeds, nearly constant above 0.5 m/s.
  The held arms' *absolute* criterion stays small while the total grows, so read that
  way (figure 11 may be either) held is roughly flat. With ε relaxed the held arms
  carry more of a much smaller total: the verdict depends on ε.

claim5: |
  Holds on the sweep's speeds with every search: the optimal arm swing is actuated,
  as the paper says; on the atlas it fails at the slowest speeds. At the faster
  speeds the swing rides on the ±60° bound θ_max: left free, the arms would swing
  further, as the paper also observed.

atlas: |
  On the branches claims 1 to 3 get the sweep's verdicts. Swing is dearer than bound
  at the slowest speeds, the low-speed region the paper implies, but there the
  orderings of claims 1 and 2 rest on which branch is lowest: each mode's quick short
  step (swing/1, bound/1) would turn them. Claim 3 rests on no branch at any checked speed. Claims 2
  and 3 hold wherever both modes have a gait.

  Claims 4 and 5 fail for reasons the sweep's speeds could not show: from about
  1.2 m/s the lowest swing gaits are quicker steps on other branches than swing/2
  (the crossings above), whose arms take a smaller share; at the slowest speeds the
  arms' share falls under 1 %, a nearly passive swing.

  The folds located by the arclength continuation are named in the ends table above; at
  a `solver` end the branch's KKT points could not be followed either (docs/atlas.md). No return map under the scaled gains is
  unstable: the instability of held's short steps is that of the sweep's fixed
  gains, not the gaits'.

human: |
  Binding the arms costs more than swinging them for the robot as for people: the
  signs agree; the sizes, of different quantities, are not compared even where they
  look alike. With the paper's ε held is far dearer than for people; with ε relaxed
  (below) the ranking of the three conditions is people's.

epsilon: |
  The held curve is the study's one assumption-sensitive result: relaxing ε from the
  paper's 0.04 rad/s brings held toward bound, nearest with no ε bound at all, while
  verdicts (2) and (3) hold for every ε. Started from the atlas, the quick search's ε = 0.04 column equals the paper
  sweep's, and no looser bound is dearer than a tighter one.

step: |
  Ruling out steps shorter than 0.3 m changes nothing for swing from 0.6 m/s up and
  little for bound there; at and below 0.5 m/s both become dearer, the more the
  slower. With that bound swing is below bound at every speed of the
  sweep: the low-speed region where bound is cheaper needs the short steps.

kappa: |
  Forcing more knee flexion at impact (κ_min from 0.01 to 0.06 rad, Assumption A4)
  makes every mode dearer at every speed, held the most. The ordering
  swing < bound < held is the same for both values above 0.2 m/s; at 0.2 m/s the
  cheapest mode changes from bound (κ_min = 0.01) to swing (0.06).

conclusion: |
  Does swinging the arms save energy? In this model, yes, above the slowest speeds:
  there swinging arms give a lower torque criterion than bound or held ones, and the
  shoulders do a real share of the work (claims 1, 3 and 5 hold on the sweep,
  independent of the search). At 0.2 m/s binding the arms is slightly cheaper, on
  the slow gait the atlas holds: the paper's low-speed region appears, and it needs
  steps shorter than 0.3 m. Holding the arms costs more than binding them at every speed.
