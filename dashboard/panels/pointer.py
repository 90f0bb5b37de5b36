"""The presenter's pointer on the speed diagrams: "Point at Ω" and its speed, under each diagram.

viser 1.1.1 forwards no plotly hover or click to Python, so the lecturer points with a control: tick "Point at Ω"
and drag (or type into) "Pointer Ω" (while off, it follows the speed slider, so the band starts at the speed
being solved); a highlight band is drawn at that speed on the amplitude–frequency and the
bifurcation diagram (dashboard/overlays.py: ``pointer_on_diagram``), for everyone, without a solve; unticking
clears it. The two diagrams' tabs each hold a copy of the two inputs (a viser widget lives in one tab), kept equal
here. In the shared mode they are shared inputs like the others: only the presenter may move them
(the room's guard; the session checks again).
"""
from __future__ import annotations

POINT_LABEL = "Point at Ω"
SPEED_LABEL = "Pointer Ω"
STEP = 0.005  # a drag step: finer than the band (4 % of the swept range) is not seen


class PointerControls:
    """Args:
        on_change: ``on_change(client)`` for a user's change of either input (viser's callback thread).
        lo, hi: the swept speed range (the slider's track).
    """

    def __init__(self, *, on_change, lo: float, hi: float):
        self.on_change = on_change
        self.lo, self.hi = float(lo), float(hi)
        self.pairs: list[tuple] = []  # (checkbox, slider) per diagram tab

    def add(self, gui) -> None:
        """One copy of the inputs, in the current tab."""
        on = gui.add_checkbox(POINT_LABEL, False, hint="a highlight band at this speed on both diagrams, for "
                                                       "everyone (no solve); untick to clear it")
        speed = gui.add_slider(SPEED_LABEL, min=self.lo, max=self.hi, step=STEP,
                               initial_value=round(0.5 * (self.lo + self.hi), 3),
                               hint="where the band is: drag, or type a speed")
        self.pairs.append((on, speed))
        for h in (on, speed):
            h.on_update(lambda event, h=h: self._changed(event, h))

    def _changed(self, event, source) -> None:
        if event.client is None:  # set from Python (the copies kept equal, a snap back)
            return
        for on, speed in self.pairs:  # the other tab's copy shows the same
            for h in (on, speed):
                if h is not source and h.label == source.label and h.value != source.value:
                    h.value = source.value
        self.on_change(event.client)

    def handles(self) -> list:
        return [h for pair in self.pairs for h in pair]

    def read(self) -> float | None:
        """The speed pointed at, or None when not pointing (a value off the track is clipped onto it)."""
        on, speed = self.pairs[0]
        if not bool(on.value):
            return None
        try:
            v = float(speed.value)
        except (TypeError, ValueError):
            return None
        return min(max(v, self.lo), self.hi) if v == v else None

    def show(self, pointing: float | None) -> None:
        """Every copy shows ``pointing`` (None: off), e.g. after a refused change."""
        for on, speed in self.pairs:
            if bool(on.value) != (pointing is not None):
                on.value = pointing is not None
            if pointing is not None and speed.value != pointing:
                speed.value = pointing

    def place(self, speed: float) -> None:
        """Every copy's slider at ``speed`` (onto the track), the checkbox as it is."""
        value = round(min(max(float(speed), self.lo), self.hi), 3)
        for _, slider in self.pairs:
            if slider.value != value:
                slider.value = value

    def set_range(self, lo: float, hi: float) -> None:
        """The slider's track follows the sweep's range (a pointer off the new range moves onto its edge)."""
        lo, hi = float(min(lo, hi)), float(max(lo, hi))
        if (lo, hi) == (self.lo, self.hi):
            return
        self.lo, self.hi = lo, hi
        for _, speed in self.pairs:
            value = min(max(float(speed.value), lo), hi)
            speed.min, speed.max = lo, hi
            if speed.value != value:
                speed.value = value
