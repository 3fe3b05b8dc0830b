"""The names a run's methods carry in its rows (``--label``): one per method, each a file name."""

from __future__ import annotations

from navbench.errors import InputError

#: Characters a label may hold: it names files and figure entries.
LABEL_CHARACTERS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-+")


def check_labels(algorithms: tuple[str, ...], labels: tuple[str, ...] | None) -> None:
    """Refuse labels that are not one per algorithm, that repeat, or that cannot name a file."""
    if labels is None:
        return
    if len(labels) != len(algorithms):
        raise InputError(
            f"--label gives {len(labels)} labels for {len(algorithms)} algorithms; give one "
            "label per algorithm, in the same order"
        )
    for label in labels:
        if not label or label.startswith(".") or not set(label) <= LABEL_CHARACTERS:
            raise InputError(
                f"label {label!r} must be letters, digits, '.', '_', '-' or '+' (it names "
                "files and figure entries), not starting with '.'"
            )
    if len(set(labels)) != len(labels):
        raise InputError(f"labels must differ from one another, got {', '.join(labels)}")
