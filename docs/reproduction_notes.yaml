# Discussion of docs/reproduction.md, written after the sweeps had run.
# scripts/make_reproduction.py puts each entry under its section; every number in the
# report's tables and verdicts is computed from the sweeps, the prose here only reads them.

intro: |
  We re-ran the paper's study with our own model of the robot (docs/model.md): the
  three arm modes at eleven speeds from 0.2 to 1.2 m/s, 51 instants per step, 8 starts
  per case plus the continuation warm starts along the speed axis (forward, then
  backward), the compiled build. The sweep was searched twice: once with screening (the
  default: every start solved on 11 instants first, the best distinct optima refined
  on 51; `configs/sweep_paper.yaml`) and once with every start solved on the 51
  instants directly (`configs/sweep_paper_direct.yaml`). The two agree to about a
  millionth (1.3e-6 at most) in 27 of the 33 cases; the screened search found lower
  held optima at five speeds (0.2 and 0.9–1.2 m/s, 30–41 % lower), the direct one a
  lower swing optimum at 0.2 m/s (claim 1). Every gait of both searches was then put
  through `armswing-verify` (dense re-check, cyclicity, criterion by adaptive
  quadrature, and a 10-step hybrid simulation with computed-torque feedback, see
  docs/verification.md), and each case below reports the lowest criterion among the
  gaits that pass all of it but the return-map stability test (a property of the
  tracking controller, discussed there); the summary's `search` and `rechecked`
  columns say where each gait came from. The lower held optima at 0.9–1.2 m/s fail the
  simulation: their swing toe grazes the ground just before the planned impact (by
  5e-5 m, within the optimizer's dense-grid tolerance), so the simulated foot lands
  early and the gait leaves the tube; the report keeps the direct search's optima
  there. 32 of the 33 reported gaits pass. The one that does not, held at 0.7 m/s (the
  same gait in both searches), meets every constraint and lands on time for five
  simulated steps, but its tracking error grows about thirty-fold per step from 1e-9
  rad, and at the sixth step it leaves the tube: the tracking controller does not
  stabilize it (its return map has a spectral radius above one), which is a finding
  about that controller rather than about the gait; it is reported, not replaced.
  The paper prints no numbers, only curves, so the comparison is claim by claim.
  Where the paper leaves a value out we use a documented assumption (docs/model.md,
  A1–A6), and the sensitivity sweeps at the end (screened, 4 starts, not simulated)
  re-run the study with the assumptions that decide a claim changed. The summaries this
  page was generated from are kept in docs/data/ (one CSV per sweep); `make
  reproduction` re-runs the sweeps and the verification and regenerates the page.

claim1: |
  Swinging the arms is cheaper than binding them above 0.5 m/s, as the paper finds; but
  in our optima it is cheaper at *every* speed, so the crossover the paper implies near
  0.5 m/s does not appear. Two checks decide why. (a) Step length: at the low speeds the
  bound optimum takes very short, quick steps (step-length figure); ruling short steps
  out (step-length sensitivity below, d ≥ 0.3 m) makes every low-speed gait much dearer
  but leaves swing below bound at every speed, so step length is not the reason.
  (b) Local optima: at 0.2 m/s the swing problem has (at least) two optima, the one in
  the table, where the arms swing and carry about one percent of the criterion, and one
  where the arms hardly move and the criterion is level with bound's (11.547 against
  11.556 N²·m·s). Only the direct search finds the first, from one of its 8 starts;
  the screened search (even from 24 starts) and the 4-start sensitivity searches all
  land on the second. A search that lands there sees swing and bound level at low
  speed, which is our best explanation of the paper's low-speed picture.

claim2: |
  Holding the arms costs more than binding them at ten of the eleven speeds, but not
  at 0.2 m/s: there the held optimum (8.99 N²·m·s, found by the screened search and
  re-checked in simulation) is below bound's (11.56) and close to swing's (8.80); the
  paper's claim, read as "at every speed", fails there. Above 0.2 m/s held is dearer
  than bound by a factor of about 2 to 5, a size set almost entirely by the bound ε on
  the arms' velocity relative to the trunk just after impact (the paper's (20),
  0.04 rad/s): the impact changes the arms' rates differently from the trunk's (they are
  separate bodies on a hinge), so ending the impact with nearly equal rates constrains
  the whole pre-impact state, and the optimizer pays for it with leg torques. The held
  problem also has other, cheaper optima that do not survive the checks: at 0.9–1.2 m/s
  (30–41 % lower) they fail the simulation (see the introduction), and at 0.8 m/s one
  at 627.6 N²·m·s overshoots a constraint by 0.010 between the optimized instants, ten
  times our dense-grid tolerance. The ε sensitivity sweep below shows how much of the
  gap ε makes.

claim3: |
  Swing is below held at every speed, by 2 % at 0.2 m/s (where held is below bound)
  and by half or more above it; it holds for every ε we tried.

claim4: |
  The first half holds: in swing, the shoulders' share of the criterion grows with
  speed (from about one percent at the slowest speed to about fourteen percent near
  1 m/s, then levelling off). The second half fails by the rule we set (the held share
  varies by more than two percentage points): the held share is largest at the slowest
  speeds and falls to a small, nearly constant value above 0.5 m/s. The arms'
  *absolute* criterion in held stays small and changes little over the whole range while
  the total grows with speed, so its share falls; read as the absolute arm criterion
  (figure 11 of the paper may be either), held is "roughly flat" next to swing's steep
  growth. With ε relaxed the held arms carry a larger part of a much smaller total
  (ε sensitivity tables), so this verdict too depends on ε.

claim5: |
  Holds without doubt: the shoulders take a tenth or more of the criterion in swing above
  0.3 m/s and their peak torques are several N·m to tens of N·m. The optimal arm swing
  is actuated, not a pendulum, as the paper says. (The swing amplitude rides on the
  ±60° bound θ_max at the faster speeds: left free the arms would swing further, as the
  paper also observed.)

human: |
  With the paper's ε the held mode is far dearer than humans find holding their arms;
  binding the arms costs our robot about as much more as it costs a human. With the ε
  bound relaxed (ε sensitivity below) the held robot comes much closer to bound, so the
  ranking of the three conditions matches the human data. The criterion is a sum of
  squared torques, not metabolic energy: only the ranking and the rough size are
  comparable.

epsilon: |
  The held curve is the one assumption-sensitive result of the study. ε = 0.04 rad/s
  (the paper's value) makes held two to five times as dear as bound above 0.2 m/s;
  ε = 0.4 rad/s brings it within 1–18 % of bound up to 1 m/s; with no ε bound it lies
  1–6 % above bound everywhere. At 1.1 and 1.2 m/s with ε = 0.4 the optimum has the
  10 rad/s joint-velocity limit active, and between the optimized instants it overshoots
  it by up to about 0.01 rad/s: more than our 1e-3 feasibility tolerance on the dense
  grid, so those two cases are reported as without a feasible optimum, not hidden. These
  sweeps use 4 starts, and it shows: at 0.2 m/s the case without an ε bound reports
  12.19 N²·m·s, dearer than the 8.99 the paper sweep found *with* the bound, although
  dropping a constraint can only lower the optimum: the 4-start search without the
  bound missed that basin (the ε = 0.04 row, the paper's setting, finds it and repeats
  the report's held values at every speed to a millionth). So claim (3)
  holds for every ε, and claim (2) holds above 0.2 m/s for every ε; at 0.2 m/s the
  held optimum below bound exists for ε = 0.04, hence also for the looser bounds.

step: |
  Ruling out steps shorter than 0.3 m changes nothing above 0.6 m/s (the optima take
  longer steps anyway) and makes the slow gaits much dearer, bound more than swing: the
  swing-versus-bound ordering is the same at every speed, with or without short steps.
  There is no crossover speed to move.

kappa: |
  Forcing more knee flexion at impact (κ_min from 0.01 to 0.06 rad, Assumption A4) makes
  swing and bound dearer by roughly a tenth to a sixth from 0.4 m/s up (their optima land
  with an almost straight knee, which the larger κ_min forbids) and leaves the held
  optima unchanged at and above 0.6 m/s, whose knees are already flexed at impact. The
  ordering swing < bound < held is the same for both values at every speed above
  0.2 m/s. The two verdicts that fail for κ_min = 0.01 fail at 0.2 m/s only, and on the
  optima this 4-start search found there: held at 8.99 (the low held optimum of the
  paper sweep) below bound, and swing at its arms-idle optimum (11.55), above that held
  value, where the paper sweep's swing optimum (8.80) is below it. With κ_min = 0.06
  the held search did not find a low optimum at 0.2 m/s (13.50). κ_min changes the
  sizes, not the claims.

conclusion: |
  Does swinging the arms save energy? In this model, yes: at every speed from 0.2 to
  1.2 m/s the optimal gait with swinging arms has a lower torque criterion than the
  same robot with its arms bound or held, and the shoulders do a real share of the work
  (claims 1, 3 and 5 hold). The paper's held mode is dearer than bound above 0.2 m/s,
  by an amount that the paper's own ε decides, but not at 0.2 m/s (claim 2 fails
  there). What we do not reproduce is a low-speed region where binding the arms is as
  good as swinging them; we find a local optimum with idle arms there, which most of
  our searches land on instead of the better one. The landscape has several optima:
  the best swing gait at 0.2 m/s and the best held gait at 0.2 m/s were each found by
  only one of our two searches, and cheaper held gaits at higher speeds are optima of
  the discretized problem that the simulation rejects.

