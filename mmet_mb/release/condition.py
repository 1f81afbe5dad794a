"""What and when to release: :class:`ReleaseAt`, :class:`ReleaseWhen` and the CLI's condition syntax.

``parse_release_when("psi=0,theta=-0.2:0.2")`` with optional ``payload=2``, ``not_before=SECONDS`` and
``pick=first|nearest``; values in rad and s, ``pi`` allowed (``theta=-pi/4:pi/4``).
"""

from __future__ import annotations

import ast
import math
import operator
from dataclasses import dataclass

from ..errors import MmetError, ParameterError

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ReleaseAt:
    """Cut the tether at a given time, s (0: the initial state)."""

    time_s: float


@dataclass(frozen=True)
class ReleaseWhen:
    """Cut at the first moment ψ of ``payload`` crosses ``psi`` (mod 2π) with θ mod 2π in ``theta_window``.

    ψ of payload 1 is the in-plane angle of the tether (hub → payload 1) from the local outward
    vertical, so ``psi=0`` puts payload 1 at the top; ``payload=2`` measures the same for payload 2
    (ψ₁ = psi + π). ``theta_window=(θ0, θ1)`` in rad, taken mod 2π (``(-0.2, 0.2)``: perigee ± 0.2 rad;
    None: any θ). ``not_before_s``: ignore crossings before this time. Crossings in either spin
    direction count. ``pick``: ``"first"`` takes the first crossing that meets the condition;
    ``"nearest"`` waits until θ leaves the window again and takes the crossing of that pass whose θ
    is nearest the window's centre (e.g. the ψ = 0 crossing closest to perigee).
    """

    psi: float = 0.0
    theta_window: tuple[float, float] | None = None
    payload: int = 1
    not_before_s: float = 0.0
    pick: str = "first"

    def describe(self) -> str:
        window = "any" if self.theta_window is None else f"[{self.theta_window[0]:.6g}, {self.theta_window[1]:.6g}]"
        text = f"psi={self.psi:.6g} rad (payload {self.payload}), theta in {window} rad"
        text += f", not before {self.not_before_s:.6g} s" if self.not_before_s else ""
        return text + (", nearest the window centre" if self.pick == "nearest" else "")


class ReleaseNotFound(MmetError, RuntimeError):
    """The release condition was not met within the searched time."""


_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}


def _number(text: str, what: str) -> float:
    """A float, ``pi`` or a small arithmetic expression of them (``-pi/4``, ``2*pi/3``)."""
    def value(node):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = value(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](value(node.left), value(node.right))
        raise ValueError
    try:
        result = value(ast.parse(text.strip(), mode="eval").body)
    except (SyntaxError, ValueError, ZeroDivisionError):
        raise ParameterError(f"--release-when: {what} = {text.strip()!r} is not a number") from None
    if not math.isfinite(result):
        raise ParameterError(f"--release-when: {what} = {text.strip()!r} is not finite")
    return result


def parse_release_when(text: str) -> ReleaseWhen:
    """Parse ``"psi=0,theta=-0.2:0.2[,payload=2][,not_before=31890][,pick=nearest]"`` (rad, s; ``pi`` allowed).

    ``psi``: target spin angle of the payload (default 0: at the top); ``theta``: true-anomaly window
    ``lo:hi`` (mod 2π; omit for any θ); ``payload``: 1 or 2; ``not_before``: earliest time, s;
    ``pick``: ``first`` (default) or ``nearest`` (the crossing of the window pass nearest its centre).
    """
    fields: dict[str, str] = {}
    for item in text.split(","):
        if not item.strip():
            continue
        key, sep, val = item.partition("=")
        key = key.strip()
        if not sep or not val.strip():
            raise ParameterError(f"--release-when: {item.strip()!r} must look like key=value "
                                 "(e.g. \"psi=0,theta=-0.2:0.2\")")
        if key not in ("psi", "theta", "payload", "not_before", "pick"):
            raise ParameterError(f"--release-when: unknown key {key!r}; allowed: psi, theta, payload, not_before, pick")
        if key in fields:
            raise ParameterError(f"--release-when: {key} is given twice")
        fields[key] = val.strip()
    psi = _number(fields["psi"], "psi") if "psi" in fields else 0.0
    window = None
    if "theta" in fields:
        lo, sep, hi = fields["theta"].partition(":")
        if not sep:
            raise ParameterError("--release-when: theta needs a window lo:hi in rad (e.g. theta=-0.2:0.2); "
                                 "a single true anomaly is almost never met at the same instant as psi")
        window = (_number(lo, "theta (low)"), _number(hi, "theta (high)"))
    payload = 1
    if "payload" in fields:
        if fields["payload"] not in ("1", "2"):
            raise ParameterError(f"--release-when: payload = {fields['payload']!r} must be 1 or 2")
        payload = int(fields["payload"])
    not_before = _number(fields["not_before"], "not_before") if "not_before" in fields else 0.0
    condition = ReleaseWhen(psi, window, payload, not_before, fields.get("pick", "first"))
    check_condition(condition)
    return condition


def check_condition(c: ReleaseWhen) -> None:
    if c.payload not in (1, 2):
        raise ParameterError(f"release payload = {c.payload!r} must be 1 or 2")
    if c.theta_window is not None:
        lo, hi = c.theta_window
        if not (math.isfinite(lo) and math.isfinite(hi)) or not 0.0 < hi - lo <= TWO_PI:
            raise ParameterError(f"release theta window ({lo:g}, {hi:g}) rad must have 0 < high − low ≤ 2π")
    if not (math.isfinite(c.not_before_s) and c.not_before_s >= 0.0):
        raise ParameterError(f"release not_before = {c.not_before_s!r} s must be ≥ 0")
    if c.pick not in ("first", "nearest"):
        raise ParameterError(f"release pick = {c.pick!r} must be first or nearest")
    if c.pick == "nearest" and c.theta_window is None:
        raise ParameterError("release pick = nearest needs a theta window (nearest to its centre)")


def in_window(theta: float, window: tuple[float, float] | None) -> bool:
    """θ (rad, any branch) lies in the window [θ0, θ1] taken mod 2π."""
    if window is None:
        return True
    lo, hi = window
    return (theta - lo) % TWO_PI <= hi - lo
