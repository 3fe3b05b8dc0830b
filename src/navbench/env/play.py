"""Driving the robot yourself: arrow keys in a pygame window, for a feel of a map.

Up drives forward, left and right turn, R restarts the map, N draws a new one, Escape quits.
Each key press is one environment step, so a person moves exactly as a policy does.
"""

from __future__ import annotations

from navbench.env.layout import FORWARD, LEFT, RIGHT
from navbench.env.navigation import NavigationEnv
from navbench.scenarios import Profile

try:
    import pygame
except ImportError as exc:  # pragma: no cover - pygame is a core dependency
    raise ImportError("navbench play needs pygame: pip install pygame") from exc

KEYS = {pygame.K_UP: FORWARD, pygame.K_LEFT: LEFT, pygame.K_RIGHT: RIGHT}


def play(profile: Profile, seed: int, max_events: int | None = None) -> str:
    """Run the game until the window closes; returns the last episode's outcome.

    ``max_events`` stops after that many handled events (for tests that post events).
    """
    env = NavigationEnv(profile=profile, render_mode="human")
    env.reset(seed=seed)
    outcome = "quit"
    handled = 0
    running = True
    while running:
        for event in pygame.event.get() or [pygame.event.wait(100)]:
            if event.type == pygame.NOEVENT:
                continue
            handled += 1
            if event.type == pygame.QUIT or (
                event.type == pygame.KEYDOWN and event.key == pygame.K_ESCAPE
            ):
                running = False
            elif event.type == pygame.KEYDOWN and event.key in KEYS:
                _, _, terminated, truncated, info = env.step(KEYS[event.key])
                if terminated or truncated:
                    outcome = info["outcome"]
                    env.reset(options={"scenario": env.scenario})
            elif event.type == pygame.KEYDOWN and event.key == pygame.K_r:
                env.reset(options={"scenario": env.scenario})
            elif event.type == pygame.KEYDOWN and event.key == pygame.K_n:
                env.reset()
            if max_events is not None and handled >= max_events:
                running = False
                break
    env.close()
    return outcome
