"""The results page and the README's summary, written from the committed tables.

Every number a reader sees is read here from ``results/*/metrics.csv`` (and
``results/bench/*.csv``), never typed: :func:`results_page` writes ``docs/results.md``,
:func:`readme_summary` the block of ``README.md`` between :data:`START` and :data:`END`. The
paper's values come from ``results/paper_values.csv``. ``make results`` runs both, and
``tests/test_results_page.py`` fails when a committed page differs from its regeneration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

#: The README's generated block lies between these two lines.
START = "<!-- results:start -->"
END = "<!-- results:end -->"
#: The paper's values, under the results root.
PAPER_VALUES = "paper_values.csv"


@dataclass(frozen=True)
class Headline:
    """One row of the results page: ``metric`` of the row of ``table`` that ``where`` selects.

    :param section: the figure it belongs to (a heading of the page)
    :param label: what the row measures, for a reader
    :param table: the CSV under the results root
    :param where: ``column=value`` pairs, ``;``-separated, that select one row (or, for
        ``count``, the rows to count)
    :param metric: the column shown, with its ``<metric>_ci_low/high`` where the table has them
    :param paper: the id of the paper's value in ``results/paper_values.csv`` (None: the paper
        has none)
    :param digits: decimals shown
    :param count: show ``<rows where metric is true>/<rows>`` instead of a mean
    :param readme: also a row of the README's summary
    :param optional: a table a figure outside ``make paper`` writes: until it exists the row says
        so (the command that writes it) instead of failing
    """

    section: str
    label: str
    table: str
    where: str
    metric: str
    paper: str | None = None
    digits: int = 2
    count: bool = False
    readme: bool = False
    optional: bool = False


F2, F3, F3V, F4, F4V = (f"{f}/metrics.csv" for f in ("fig2", "fig3", "fig3_variants", "fig4", "fig4_variants"))
LOW = "lowlevel/metrics.csv"
NET = "fig_network/metrics.csv"
#: The figure policy (``conf/reproduce.yaml``'s ``policy_dir``), whose low-level rows the page heads.
FIGURE_POLICY = "vessels_robust_memory_still"
#: The network figure's section and the learned policy of its phase diagram.
NETWORK_SECTION = "Network figure: delivery in vessel networks with flow"
NETWORK_POLICY = "zero_shot"

#: The headline rows, in page order; Fig. 3's and 4's plain rows are the paper's Algorithm 1,
#: ``+ recovery`` rows add the recovery rule (``results/fig{3,4}_variants``).
HEADLINES: tuple[Headline, ...] = (
    Headline(
        "Fig. 2: free space", "lattice targets reached, still fluid", F2, "case=lattice", "arrived", "fig2_lattice", count=True
    ),
    Headline(
        "Fig. 2: free space",
        "reached, flow 0.5 v_sp, remapped",
        F2,
        "case=lattice_flow0.5_remap",
        "arrived",
        "fig2_flow",
        count=True,
    ),
    Headline(
        "Fig. 2: free space",
        "reached, flow 0.8 v_sp, remapped",
        F2,
        "case=lattice_flow0.8_remap",
        "arrived",
        "fig2_flow",
        count=True,
    ),
    Headline("Fig. 2: free space", "reached, flow 0.8 v_sp, plain policy", F2, "case=lattice_flow0.8", "arrived", count=True),
    Headline(
        "Fig. 2: free space",
        "hovering radius after arrival (a)",
        "fig2/hovering.csv",
        "",
        "mean_distance_after_arrival_a",
        "fig2_hovering",
    ),
    Headline(
        "Fig. 3: vessels",
        "lattice targets reached, R50 2 %, centre start",
        F3,
        "case=lattice_centre",
        "success_fraction",
        "fig3_lattice",
    ),
    Headline(
        "Fig. 3: vessels", "free-space path speed / v_sp", F3, "case=free", "speed_ratio", "fig3_free_speed", 3, readme=True
    ),
    Headline("Fig. 3: vessels", "success, R12 10 %", F3, "case=R12_f10", "success_fraction", "fig3_success", readme=True),
    Headline(
        "Fig. 3: vessels",
        "success, R12 10 % + recovery",
        F3V,
        "case=R12_f10_recovery",
        "success_fraction",
        "fig3_success",
        readme=True,
    ),
    Headline("Fig. 3: vessels", "success, R25 10 %", F3, "case=R25_f10", "success_fraction", "fig3_success"),
    Headline(
        "Fig. 3: vessels", "success, R25 10 % + recovery", F3V, "case=R25_f10_recovery", "success_fraction", "fig3_success"
    ),
    Headline("Fig. 3: vessels", "success, R50 5 %", F3, "case=R50_f5", "success_fraction", "fig3_success"),
    Headline("Fig. 3: vessels", "success, R50 10 %", F3, "case=R50_f10", "success_fraction", "fig3_success", readme=True),
    Headline("Fig. 3: vessels", "success, curved R1 = 5, 10 %", F3, "case=curved_R1_5", "success_fraction", "fig3_curved"),
    Headline("Fig. 3: vessels", "success, curved R1 = 15, 10 %", F3, "case=curved_R1_15", "success_fraction", "fig3_curved"),
    Headline("Fig. 3: vessels", "speed ratio, R12 10 %", F3, "case=R12_f10", "speed_ratio"),
    Headline("Fig. 3: vessels", "speed ratio, R25 10 %", F3, "case=R25_f10", "speed_ratio"),
    Headline("Fig. 3: vessels", "speed ratio, R50 5 %", F3, "case=R50_f5", "speed_ratio"),
    Headline("Fig. 3: vessels", "speed ratio, R50 10 %", F3, "case=R50_f10", "speed_ratio"),
    Headline("Fig. 3: vessels", "success, R25 10 %, moving RBCs", F3, "case=R25_f10_moving", "success_fraction"),
    Headline("Fig. 3: vessels", "success, R12 10 %, route-planning oracle", F3, "case=R12_f10_oracle", "success_fraction"),
    Headline("Fig. 3: vessels", "success, R12 10 %, direct steering", F3, "case=R12_f10_direct", "success_fraction"),
    Headline(
        "Fig. 4: patrol", "elevation speed / optimal, 0 %", F4, "case=f0_learned", "elevation_speed_ratio", "fig4_speed_f0"
    ),
    Headline(
        "Fig. 4: patrol", "elevation speed / optimal, 5 %", F4, "case=f5_learned", "elevation_speed_ratio", "fig4_speed_f5"
    ),
    Headline(
        "Fig. 4: patrol",
        "elevation speed / optimal, 5 % + recovery",
        F4V,
        "case=f5_recovery",
        "elevation_speed_ratio",
        "fig4_speed_f5",
    ),
    Headline(
        "Fig. 4: patrol", "elevation speed / optimal, 10 %", F4, "case=f10_learned", "elevation_speed_ratio", "fig4_speed_f10"
    ),
    Headline(
        "Fig. 4: patrol",
        "elevation speed / optimal, 10 % + recovery",
        F4V,
        "case=f10_recovery",
        "elevation_speed_ratio",
        "fig4_speed_f10",
        readme=True,
    ),
    Headline("Fig. 4: patrol", "elevation speed / optimal, 10 %, oracle", F4, "case=f10_oracle", "elevation_speed_ratio"),
    Headline("Fig. 4: patrol", "mean DTW deviation (a), 0 %", F4, "case=f0_learned", "mean_deviation_a", "fig4_dev_f0"),
    Headline("Fig. 4: patrol", "mean DTW deviation (a), 5 %", F4, "case=f5_learned", "mean_deviation_a", "fig4_dev_f5"),
    Headline("Fig. 4: patrol", "mean DTW deviation (a), 10 %", F4, "case=f10_learned", "mean_deviation_a", "fig4_dev_f10"),
    Headline(
        "Fig. 5: the critic",
        "Spearman(V, V_est), toy environment",
        "fig5/metrics.csv",
        "case=toy;orientation=sampled;estimate=shortest_path",
        "spearman",
        "fig5_value",
        3,
        readme=True,
    ),
    Headline(
        "Fig. 5: the critic",
        "Spearman(V, V_est), R50 10 %",
        "fig5/metrics.csv",
        "case=R50_f10;orientation=sampled;estimate=shortest_path",
        "spearman",
        "fig5_value",
        3,
    ),
    Headline(
        "Fig. S4: turning radius",
        "reached, R = 2 a, rescaled",
        "figS4/metrics.csv",
        "case=R2",
        "arrived_fraction",
        "figS4_rescaled",
    ),
    Headline(
        "Fig. S4: turning radius",
        "reached, R = 4 a, rescaled",
        "figS4/metrics.csv",
        "case=R4",
        "arrived_fraction",
        "figS4_rescaled",
    ),
    Headline(
        "Fig. S5: free-space flow",
        "steps / optimum, 0.8 v_sp along x, remapped",
        "figS5/metrics.csv",
        "case=x_0.8_remap",
        "steps_over_optimal",
        "figS5_flow",
    ),
    Headline(
        "Fig. S5: free-space flow",
        "steps / optimum, 0.8 v_sp along x, plain",
        "figS5/metrics.csv",
        "case=x_0.8",
        "steps_over_optimal",
    ),
    Headline(
        "Fig. S6: flow in vessels",
        "success, R50 5 %, 0.5 v_sp against, remapped",
        "figS6/metrics.csv",
        "case=f5_axis0.5_remap",
        "success_fraction",
        "figS6_success",
    ),
    Headline(
        "Fig. S6: flow in vessels",
        "success, R50 5 %, 0.5 v_sp across, remapped",
        "figS6/metrics.csv",
        "case=f5_across0.5_remap",
        "success_fraction",
        "figS6_success",
    ),
    Headline(
        "Fig. S6: flow in vessels",
        "success, R50 10 %, 0.5 v_sp across, plain",
        "figS6/metrics.csv",
        "case=f10_across0.5",
        "success_fraction",
    ),
    Headline(
        "Low-level policy (test maps)",
        "success, R50 10 %",
        LOW,
        f"policy={FIGURE_POLICY};world=R50_f10",
        "success_fraction",
        digits=3,
    ),
    Headline(
        "Low-level policy (test maps)",
        "success, R50 10 %, noise off",
        LOW,
        f"policy={FIGURE_POLICY};world=R50_f10_noiseless",
        "success_fraction",
        digits=3,
    ),
    Headline(
        "Low-level policy (test maps)",
        "steps / straight-line optimum, R50 10 %",
        LOW,
        f"policy={FIGURE_POLICY};world=R50_f10",
        "steps_over_optimal",
    ),
    Headline(
        "Low-level policy (test maps)",
        "steps / optimum, R50 10 %, route oracle",
        LOW,
        "policy=route_oracle;world=R50_f10",
        "steps_over_optimal",
    ),
    Headline(
        "Low-level policy (test maps)",
        "success, R12 10 %",
        LOW,
        f"policy={FIGURE_POLICY};world=R12_f10",
        "success_fraction",
        digits=3,
    ),
    Headline(
        NETWORK_SECTION,
        "learned success, downstream, 0.5 v_sp, 10 % RBCs",
        NET,
        f"policy={NETWORK_POLICY};direction=downstream;mean_flow=0.5;rbc_fraction=0.1",
        "success_fraction",
        readme=True,
        optional=True,
    ),
    Headline(
        NETWORK_SECTION,
        "learned success, upstream, 0.5 v_sp, 10 % RBCs",
        NET,
        f"policy={NETWORK_POLICY};direction=upstream;mean_flow=0.5;rbc_fraction=0.1",
        "success_fraction",
        optional=True,
    ),
    Headline(
        NETWORK_SECTION,
        "learned time / time-optimal, downstream, 0.5 v_sp, 10 %",
        NET,
        f"policy={NETWORK_POLICY};direction=downstream;mean_flow=0.5;rbc_fraction=0.1",
        "time_over_optimum",
        optional=True,
    ),
    Headline(
        NETWORK_SECTION,
        "oracle time / time-optimal, downstream, 0.5 v_sp, 10 %",
        NET,
        "controller=oracle;direction=downstream;mean_flow=0.5;rbc_fraction=0.1",
        "time_over_optimum",
        optional=True,
    ),
)

#: What an optional headline shows before its table exists.
NOT_RUN = "not run yet"


def _make_target(table: str) -> str:
    """The make target that writes ``table`` (a path under the results root): its folder, dashed."""
    return f"make {table.split('/')[0].replace('_', '-')}"


def _missing(table: str, what: str) -> list[str]:
    """What an optional section says before its table exists: the target that writes it."""
    return [f"{what} appears here once `{_make_target(table)}` has written `results/{table}`.", ""]


def _select(table: pd.DataFrame, where: str, name: str) -> pd.DataFrame:
    rows = table
    for pair in filter(None, where.split(";")):
        col, _, value = pair.partition("=")
        rows = rows[rows[col].astype(str) == value]
    if rows.empty:
        raise KeyError(f"{name}: no row where {where!r}")
    return rows


def _number(value: float, digits: int) -> str:
    return "—" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def measured(h: Headline, root: Path) -> tuple[str, str]:
    """``(ours, replicates)`` of headline ``h`` from its table under ``root``: the mean with its
    95 % interval, and what the interval is over (maps x robots, repeats, states)."""
    if h.optional and not (root / h.table).is_file():
        return NOT_RUN, f"`{_make_target(h.table)}`"
    table = pd.read_csv(root / h.table)
    rows = _select(table, h.where, h.table)
    if h.count:
        hit = rows[h.metric].astype(bool)
        return f"{int(hit.sum())}/{len(hit)}", f"{len(hit)} targets, 1 run"
    if len(rows) != 1:
        raise KeyError(f"{h.table}: {len(rows)} rows where {h.where!r}; a headline needs one")
    row = rows.iloc[0]
    value = _number(row[h.metric], h.digits)
    low, high = row.get(f"{h.metric}_ci_low"), row.get(f"{h.metric}_ci_high")
    if low is not None and not math.isnan(low):
        value += f" [{_number(low, h.digits)}, {_number(high, h.digits)}]"
    return value, _replicates(row)


def _replicates(row: pd.Series) -> str:
    """What a row's interval is over, from its count columns."""
    per_map = next((row[c] for c in ("n_robots", "n_episodes_per_map") if c in row and not pd.isna(row[c])), None)
    if "n_networks" in row and not pd.isna(row["n_networks"]):
        nets = int(row["n_networks"])
        return f"{nets} network{'s' * (nets != 1)} × {int(row['n_robots'])}" + ("" if nets > 1 else ", no interval")
    if "n_maps" in row and not pd.isna(row["n_maps"]):
        maps = int(row["n_maps"])
        text = f"{maps} map{'s' * (maps != 1)}"
        if per_map is not None:
            text += f" × {int(per_map)}"
        if "n_states" in row:
            text += f", {int(row['n_states'])} states"
        return text + ("" if maps > 1 or "n_states" in row else ", no interval")
    if "n_repeats" in row:
        return f"{int(row['n_repeats'])} repeats × {int(row.get('n_targets', 26))} targets"
    return "1 run"


def paper_values(root: Path) -> dict[str, str]:
    """The paper's value of each id of ``results/paper_values.csv``."""
    table = pd.read_csv(root / PAPER_VALUES, dtype=str)
    return dict(zip(table["id"], table["paper"], strict=True))


def _md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    return [f"| {' | '.join(header)} |", f"|{'---|' * len(header)}", *(f"| {' | '.join(r)} |" for r in rows)]


def _section_rows(root: Path, headlines: tuple[Headline, ...]) -> dict[str, list[list[str]]]:
    paper = paper_values(root)
    sections: dict[str, list[list[str]]] = {}
    for h in headlines:
        ours, over = measured(h, root)
        sections.setdefault(h.section, []).append([h.label, paper[h.paper] if h.paper else "—", ours, over, f"`{h.table}`"])
    return sections


def _timings(root: Path) -> list[str]:
    """The benchmark tables, each with the machine it came from (or what its file records)."""
    lines = ["## Timings", ""]
    figures = pd.read_csv(root / "bench/figures.csv")
    where = _machine(figures)
    lines += [f"`make bench-figures` (`results/bench/figures.csv`; {where}):", ""]
    rows = [
        [f"`make {r.target}`" if r.target != "total" else "all of `make paper`", f"{r.wall_s / 60:.1f}", f"{r.cpu_s / 60:.1f}"]
        for r in figures.itertuples()
    ]
    lines += _md_table(["target", "wall clock (min)", "CPU time (min)"], rows)
    simulator = pd.read_csv(root / "bench/simulator.csv")
    lines += ["", f"`make bench` (`results/bench/simulator.csv`; {_machine(simulator)}):", ""]
    rows = [
        [r.component, getattr(r, "world", "R50_H100_f10"), str(r.batch), str(r.sensor_voxels), f"{r.per_second:,.0f}"]
        for r in simulator.itertuples()
    ]
    lines += _md_table(["component", "world", "batch", "sensor voxels", "per second"], rows)
    training = pd.read_csv(root / "bench/training.csv")
    lines += ["", f"`make bench-training` (`results/bench/training.csv`; {_machine(training)}):", ""]
    rows = [
        [
            str(r.batch_size),
            str(r.torch_threads),
            "yes" if str(r.glibc_tunables) == "True" else "no",
            "yes" if str(r.side_by_side) == "True" else "no",
            "default" if pd.isna(r.numba_threads) else str(int(r.numba_threads)),
            "—" if pd.isna(r.pinned_core) else f"core {int(r.pinned_core)}",
            f"{r.gradient_steps_per_s:.1f}",
        ]
        for r in training.itertuples()
    ]
    header = [
        "batch",
        "torch threads",
        "glibc tunables",
        "two runs side by side",
        "numba threads",
        "pinned",
        "gradient steps/s",
    ]
    lines += _md_table(header, rows)
    placement = pd.read_csv(root / "bench/placement.csv")
    threads = (
        ", ".join(sorted(placement.numba_threads.astype(str).unique())) if "numba_threads" in placement else "not recorded"
    )
    lines += [
        "",
        f"`make bench-placement` (`results/bench/placement.csv`; {_machine(placement)}; numba threads: {threads}):",
        "",
    ]
    rows = [
        [r.map, r.placement, f"{r.rbc_fraction:g}", f"{r.achieved:.4f}", str(r.n_rbcs), f"{r.cpu_s:.1f}"]
        for r in placement.itertuples()
    ]
    lines += _md_table(["map", "placement", "fraction asked", "reached", "RBCs", "CPU time (s)"], rows)
    return lines


def _machine(table: pd.DataFrame) -> str:
    """Which machine a benchmark table came from, from what the file records."""
    if "machine" in table:
        text = ", ".join(sorted(table.machine.dropna().astype(str).unique()))
    else:
        text = "machine not recorded in the file"
        if "cores" in table:
            text += f"; {int(table.cores.iloc[0])} cores"
    if "date" in table:
        text += f", {table.date.iloc[0]}"
    if "git_commit" in table and not pd.isna(table.git_commit.iloc[0]):
        text += f", commit `{str(table.git_commit.iloc[0])[:10]}`"
    return text


def results_page(root: Path, headlines: tuple[Headline, ...] = HEADLINES) -> str:
    """``docs/results.md``: every headline row, the paper's value beside ours, then the timings."""
    lines = [
        "# Results",
        "",
        "<!-- Generated by `make results` (python -m microbot_rl.cli.results) from results/*/metrics.csv,",
        "     results/bench/*.csv and results/paper_values.csv. Do not edit: edit those, then rerun. -->",
        "",
        "Each number is the mean over maps with its 95 % interval in brackets "
        "([metrics and intervals](metrics.md)); *over* says what the interval is over "
        "(maps × robots a map). Plain rows are the paper's Algorithm 1; *+ recovery* adds the "
        "recovery rule. The paper's values are those of its text and figures (`results/paper_values.csv`).",
        "",
    ]
    for section, rows in _section_rows(root, headlines).items():
        lines += [f"## {section}", ""]
        lines += _md_table(["quantity", "paper", "ours", "over", "table"], rows)
        lines.append("")
        if section == NETWORK_SECTION:
            lines += _phase_diagram(root)
    lines += _selection(root)
    lines += _held(root)
    lines += _fig5_candidates(root)
    lines += _timings(root)
    return "\n".join(lines) + "\n"


def _with_ci(row: pd.Series, metric: str, digits: int) -> str:
    """``mean [low, high]`` of ``metric`` in ``row`` (the mean alone where it has no interval)."""
    text = _number(row[metric], digits)
    low = row.get(f"{metric}_ci_low")
    if low is not None and not pd.isna(low):
        text += f" [{_number(low, digits)}, {_number(row[f'{metric}_ci_high'], digits)}]"
    return text


def _phase_diagram(root: Path) -> list[str]:
    """The network figure's phase diagram as tables: the learned policy's success (mean over
    networks) over mean flow and hematocrit, one table per direction; nothing before the run."""
    path = root / NET
    if not path.is_file():
        return _missing(NET, "The phase diagram")
    table = pd.read_csv(path)
    learned = table[(table.controller == "learned") & (table.policy == NETWORK_POLICY)]
    lines = [
        f"Phase diagram: success of the learned policy (`{NETWORK_POLICY}`) by mean flow in the root vessel "
        "(columns, units of v_sp) and hematocrit (rows), mean over networks [95 % interval] "
        "(`results/fig_network/metrics.csv`).",
        "",
    ]
    for direction, rows in learned.groupby("direction", sort=True):
        cells = rows.assign(text=[_with_ci(r, "success_fraction", 2) for _, r in rows.iterrows()])
        grid = cells.pivot_table(index="rbc_fraction", columns="mean_flow", values="text", aggfunc="first")
        header = [f"{direction}: hematocrit / mean flow", *(f"{v:g} v_sp" for v in grid.columns)]
        body = [[f"{100 * f:.0f} %", *(str(v) if isinstance(v, str) else "—" for v in grid.loc[f])] for f in grid.index]
        lines += [*_md_table(header, body), ""]
    return lines


#: Model selection's table (``make validate``): every candidate and ablation run on validation maps.
VALIDATION = "lowlevel/validation.csv"


def _selection(root: Path) -> list[str]:
    """Every row of the model-selection table: each candidate policy, ablation runs included, on
    the validation maps (``R50_f10_noiseless``: the authors' noise-free world)."""
    path = root / VALIDATION
    if not path.is_file():
        return []
    table = pd.read_csv(path)
    rows = []
    for _, r in table.iterrows():
        metrics = ("success_fraction", "steps_over_optimal", "median_steps_over_optimal", "slow_fraction")
        rows.append([f"`{r.policy}`", str(r.world), *(_with_ci(r, m, 3) for m in metrics), _replicates(r)])
    header = ["policy", "world", "success", "steps / optimal", "median steps / optimal", "slow share", "over"]
    intro = (
        "Model selection reads these rows only (`make validate`, validation maps 2001-2004, Brownian noise on "
        "unless the world says *noiseless*); the figures report on figure maps. Ablation runs keep the rows their "
        "weights made ([what was tried](what-was-tried.md))."
    )
    return [
        "## Model selection (validation maps)",
        "",
        intro,
        "",
        *_md_table(header, rows),
        "",
        f"Source: `{VALIDATION}`.",
        "",
    ]


#: The critic where robots are held behind RBCs (``make held``): V against the return that followed.
HELD = "held/metrics.csv"


def _held(root: Path) -> list[str]:
    """Every row of the held-critic table: per case and policy, the share of states in which the
    robot is held behind RBCs, the critic's value there, the return that followed, and the optimism."""
    lines = ["## The critic where robots are held (make held)", ""]
    path = root / HELD
    if not path.is_file():
        return lines + _missing(HELD, "This table")
    table = pd.read_csv(path)
    metrics = ("held_fraction", "V_held", "G_held", "optimism_held")
    rows = [[str(r.case), f"`{r.policy}`", *(_with_ci(r, m, 2) for m in metrics), _replicates(r)] for _, r in table.iterrows()]
    intro = (
        "A state is *held* when the robot came almost no closer to its target over the last steps (pressed against "
        "RBCs). V is the policy's critic, Q(s, mu(s)), in the held states; G the discounted return the policy then "
        "collected (an upper bound for a robot that never arrived); V − G > 0 is optimism: the critic expects more "
        "than the robot gets. Low-level test maps, noise on."
    )
    header = ["case", "policy", "held share", "V held", "G held", "optimism V − G", "over"]
    return [*lines, intro, "", *_md_table(header, rows), "", f"Source: `{HELD}`.", ""]


#: Fig. 5's measure for candidate policies (``make fig5-candidates``): Spearman(V, V_est).
FIG5_CANDIDATES = "fig5_candidates/metrics.csv"
#: Issue 20's target for the critic: Spearman(V, V_est) at least this among states behind RBCs (also
#: the line of ``fig5_candidates.png``).
CRITIC_TARGET = 0.7


def _fig5_candidates(root: Path) -> list[str]:
    """Fig. 5's Spearman(V, V_est) per candidate policy and kind of world (sampled headings, the
    shortest-path estimate), over all states and over the states behind RBCs, with the issue's target."""
    lines = ["## Fig. 5's measure per candidate (make fig5-candidates)", ""]
    path = root / FIG5_CANDIDATES
    if not path.is_file():
        return lines + _missing(FIG5_CANDIDATES, "This table")
    table = _select(pd.read_csv(path), "orientation=sampled;estimate=shortest_path", FIG5_CANDIDATES)
    rows, meet = [], []
    for (policy, kind), group in table.groupby(["policy", "kind"], sort=False):
        by_states = {str(r.states): r for _, r in group.iterrows()}
        behind = by_states.get("behind_rbcs")
        rows.append(
            [
                f"`{policy}`",
                str(kind),
                *(_with_ci(by_states[s], "spearman", 3) if s in by_states else "—" for s in ("all", "behind_rbcs")),
                "—" if behind is None else f"{_replicates(behind)}; {behind.interval}",
            ]
        )
        if behind is not None and behind.spearman >= CRITIC_TARGET:
            meet.append(f"`{policy}` ({kind})")
    intro = (
        "Spearman rank correlation between the critic's value V and the estimate V_est from the shortest path "
        "around RBCs (headings sampled), with its 95 % interval; *behind RBCs* keeps the states where the RBCs force "
        "a detour (Fig. 5C). The toy's interval is a bootstrap over its states, a vessel's a t-interval over maps."
    )
    target = f"The issue's target is Spearman ≥ {CRITIC_TARGET:g} among the states behind RBCs: " + (
        f"met by {', '.join(meet)}." if meet else "no candidate meets it yet."
    )
    header = ["policy", "kind", "Spearman, all states", "Spearman, behind RBCs", "behind RBCs: over"]
    return [*lines, intro, "", *_md_table(header, rows), "", target, "", f"Source: `{FIG5_CANDIDATES}`.", ""]


def readme_summary(root: Path, headlines: tuple[Headline, ...] = HEADLINES) -> str:
    """The README's block: the ``readme`` headlines as a short table, between the markers."""
    paper = paper_values(root)
    rows = []
    for h in headlines:
        if h.readme:
            ours, _ = measured(h, root)
            rows.append([h.section.split(":")[0], h.label, paper[h.paper] if h.paper else "—", ours])
    lines = [START, *_md_table(["figure", "quantity", "paper", "ours: mean [95 % CI], `results/*/metrics.csv`"], rows), END]
    return "\n".join(lines)


def with_summary(readme: str, summary: str) -> str:
    """``readme`` with its block between :data:`START` and :data:`END` replaced by ``summary``.

    :raises ValueError: if the README lacks the markers
    """
    head, start, rest = readme.partition(START)
    _, end, tail = rest.partition(END)
    if not start or not end:
        raise ValueError(f"README.md needs the lines {START} and {END} around its results summary")
    return head + summary + tail
