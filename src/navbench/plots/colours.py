"""One colour per method in every figure: the comparison charts, robustness curves and
trajectories all look a method up here, so a method keeps its colour between figures and
between reports."""

from __future__ import annotations

import hashlib

#: The built-in methods' colours (matplotlib's tab10 and tab20 entries, fixed by name).
BUILTIN: dict[str, str] = {
    "ppo": "#1f77b4",
    "a2c": "#aec7e8",
    "dqn": "#17becf",
    "astar": "#ff7f0e",
    "optimal": "#2ca02c",
    "rrt": "#98df8a",
    "rrtconnect": "#d62728",
    "rrtstar": "#9467bd",
    "informed_rrtstar": "#c5b0d5",
    "bitstar": "#8c564b",
    "prmstar": "#c49c94",
    "astar_replan": "#e377c2",
    "dstar_lite": "#7f7f7f",
    "dwa": "#bcbd22",
}

#: Colours for other methods (plug-ins, labelled methods), chosen by a hash of the name.
OTHERS = ("#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173", "#3182bd", "#e6550d", "#31a354")


def method_colour(name: str) -> str:
    """The colour of method ``name``: its own for a built-in, else one of :data:`OTHERS` by a
    hash of the name (the same in every process, unlike Python's ``hash``)."""
    if name in BUILTIN:
        return BUILTIN[name]
    digest = hashlib.sha256(name.encode("utf-8")).digest()
    return OTHERS[digest[0] % len(OTHERS)]
