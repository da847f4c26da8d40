"""Checks of command-line input, each failing with a one-line :class:`ValueError`.

Every message names the option, the value given and what is allowed, e.g.
``--agent.sac.tau must be in (0, 1], got 2.0``; ``sesac.cli.main`` prints it as
``sesac <command>: error: <message>`` and exits with 2, before any work starts.

Range checks (:func:`require`) are cheap and pure: the argument dataclasses call them from
``__post_init__``. The others look at the file system or at the installed JSBSim data, so the
dataclasses call them from a ``validate()`` method that only the command line runs (a library
caller that builds a configuration from a saved file must not fail because, say, the folder is
read-only now).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path


def require(ok: bool, option: str, value: object, allowed: str) -> None:
    """Raise ``ValueError("<option> must be <allowed>, got <value>")`` unless ``ok``."""
    if not ok:
        raise ValueError(f"{option} must be {allowed}, got {value!r}")


def finite(x: float) -> bool:
    """Whether ``x`` is a finite number (tyro accepts ``nan`` and ``inf`` for a float)."""
    return math.isfinite(x)


def check_rates(agent_hz: int, sim_hz: int, prefix: str = "--") -> None:
    """``--sim-hz`` positive and ``--agent-hz`` one of its divisors (whole simulation steps per
    action); ``prefix`` is how the options are spelled before their names (``--env.``)."""
    require(sim_hz >= 1, f"{prefix}sim-hz", sim_hz, "at least 1")
    divisors = [d for d in range(1, sim_hz + 1) if sim_hz % d == 0]
    shown = ", ".join(map(str, divisors)) if len(divisors) <= 24 else f"{divisors[0]}, ..., {divisors[-1]}"
    require(agent_hz in divisors, f"{prefix}agent-hz", agent_hz, f"a divisor of {prefix}sim-hz {sim_hz} ({shown})")


def check_fly_on(fly_on: float | None, suite: str | None) -> None:
    """``--fly-on`` (``sesac evaluate`` and ``sesac fly``): only with ``--suite``, and a positive,
    finite number of seconds. Whether the mission is MTCM is each command's own check."""
    if fly_on is not None:
        require(suite is not None, "--fly-on", fly_on, "used with --suite")
        require(fly_on > 0.0 and finite(fly_on), "--fly-on", fly_on, "a positive number of seconds")


def check_aircraft(name: str, option: str = "--aircraft") -> None:
    """The aircraft must be one of the JSBSim data (``<root>/aircraft/<name>/<name>.xml``)."""
    from sesac.sim.simulation import available_aircraft  # imports jsbsim: only when checked

    known = available_aircraft()
    require(name in known, option, name, f"an aircraft of the JSBSim data ({', '.join(known)})")


def _writable(folder: Path) -> bool:
    # Try it rather than ask os.access: root passes every permission test, and some file systems
    # (/proc, read-only mounts seen through a container) refuse what the permission bits allow.
    try:
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


def _nearest_existing(path: Path) -> Path:
    path = path.absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_out_dir(path: Path, option: str = "--out") -> None:
    """``path`` is a folder, or can be made one, and can be written to."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{option} must be a folder, got {str(path)!r}, which is a file")
    base = _nearest_existing(path)
    if not base.is_dir():
        raise ValueError(f"{option} must be a folder that can be made, got {str(path)!r}: {str(base)!r} is a file")
    if not _writable(base):
        raise ValueError(f"{option} must be a writable folder, got {str(path)!r}: {str(base)!r} cannot be written")


def check_out_file(path: Path, option: str) -> None:
    """``path`` is a file, or can be made one, in a folder that can be written to."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{option} must be a file, got {str(path)!r}, which is a folder")
    base = _nearest_existing(path.parent)
    if not base.is_dir():
        raise ValueError(f"{option} must be a file in a folder that can be made, got {str(path)!r}: {str(base)!r} is a file")
    if not _writable(base):
        raise ValueError(f"{option} must be a file in a writable folder, got {str(path)!r}: {str(base)!r} cannot be written")


def check_hold(mission: str | None, hold_s: float | None, band_km: tuple[float, float] | None, collision_km: float | None,
               agent_hz: int, prefix: str = "--") -> None:
    """The hold mode's options (``sesac fly --hold-s``; ``sesac train --env.mtcm-hold-s``, ``prefix``
    ``--env.mtcm-``): MTCM only (unless ``mission`` is None: the caller checks it), a positive whole
    number of agent steps; the band and the collision
    range only with it, the band NEAR FAR with 0 <= NEAR < FAR, the collision range at least 0."""
    if hold_s is not None:
        require(mission in (None, "mtcm"), f"{prefix}hold-s", hold_s, "used with --mission mtcm (PAM has no chase to hold)")
        steps = hold_s * agent_hz
        require(hold_s > 0.0 and finite(hold_s) and abs(steps - round(steps)) < 1e-9, f"{prefix}hold-s", hold_s,
                f"a positive whole number of agent steps (1/{agent_hz} s)")
    for name, value in (("hold-band-km", band_km), ("hold-collision-km", collision_km)):
        require(value is None or hold_s is not None, f"{prefix}{name}", value, f"used with {prefix}hold-s")
    if band_km is not None:
        near, far = band_km
        require(0.0 <= near < far and finite(far), f"{prefix}hold-band-km", band_km, "NEAR FAR [km] with 0 <= NEAR < FAR")
    if collision_km is not None:
        require(collision_km >= 0.0 and finite(collision_km), f"{prefix}hold-collision-km", collision_km,
                "a finite number of km at least 0")


def hold_settings(hold_s: float | None, band_km: tuple[float, float] | None, collision_km: float | None) -> dict:
    """The keywords of ``sesac.envs.make`` for the hold mode (none for what is not given)."""
    given = {"hold_s": hold_s, "hold_band_km": None if band_km is None else tuple(band_km),
             "hold_collision_km": collision_km}
    return {k: v for k, v in given.items() if v is not None}
