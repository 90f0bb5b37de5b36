"""The 3D view: two extruded gears meshing in slow motion, the DTE added to the gear angle, contact states flashed.

Geometry is sent once per gear pair; the animation thread then sets only orientations (``wxyz``, ~100 B a
message) and, when the contact state changes, the highlight colours and visibility. Everything it touches is a
viser handle, and viser queues handle updates thread-safely; the per-frame assignments sit in ``atomic()`` so
both gears land in the same websocket window.

The animation never slows an answer: in viser's client a scene message queues a 3D frame, and GUI messages (the
plots) queued behind it wait for that frame; in software WebGL a frame takes 0.1-0.7 s. So the session holds the
animation while a request is on its way (``hold``) and lifts it when the answer is drawn (``resume``); while a
slider is dragged the requests follow one another and the gears stay still.
"""
from __future__ import annotations

import math
import threading
import time

import numpy as np

from .contact_view import NOT_DATA
from .gears3d import MeshKinematics, gear_mesh, quat_z

PINION_RGB, GEAR_RGB = (120, 160, 225), (225, 190, 125)  # light: no environment map lights them
STATE_RGB = {1: (40, 170, 80), 0: (240, 190, 0), -1: (220, 40, 40)}
STATE_TEXT = {1: "drive-side contact", 0: "CONTACT LOSS (free flight in the backlash)", -1: "BACKSIDE IMPACT"}
MAX_PAIRS = 3  # contact ratio < 3 for any spur pair
HOLD_MAX_S = 5.0  # a request's hold lapses by itself after this long: a lost or failed answer must not stop the gears
# After an answer is drawn the gears wait this long before the next scene message: the plots' messages reach the
# browser alone and are applied at once, not behind a 3D frame; the next slider move usually comes within it.
RESUME_AFTER_S = 0.5


class GearScene:
    """Owns the scene nodes under ``root`` and the animation thread.

    Args:
        scene: ``server.scene`` (shared) or ``client.scene`` (private mode).
        atomic: a context-manager factory (``server.atomic``) so a frame's updates travel together.
        fps: animation frame rate.
    """

    def __init__(self, scene, *, atomic=None, fps: float = 25.0, root: str = "/gears"):
        self.scene = scene
        self.atomic = atomic
        self.fps = fps
        self.root = root
        self.animate = True
        self.rate_cycles_per_s = 0.5  # slow motion: mesh cycles shown per second of real time
        self.magnification = 20.0  # DTE magnification for the eye (1 = true size)
        self.hold_s = 0.35  # a contact loss or backside impact stays lit at least this long (real time)
        self._lock = threading.Lock()
        self._kin: MeshKinematics | None = None
        self._resp = None
        self._cycles = 0.0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._nodes: dict = {}
        self._last_state = None
        self._flash_until = 0.0
        self._flash_state = 1
        self._hold_until = 0.0  # time.monotonic() before which no animation frame is sent
        self.frames = 0

    # --- content ---
    def set_pair(self, pair) -> None:
        """(Re)build the gear meshes, the line of action and the labels for a GearPair."""
        kin = MeshKinematics(pair)
        m1, m2 = gear_mesh(pair.pinion), gear_mesh(pair.gear)
        sc, r = self.scene, self.root
        with self._lock:
            for h in self._nodes.get("all", []):
                h.remove()
            nodes: dict = {"all": []}
            add = nodes["all"].append
            base = sc.add_frame(r, show_axes=False)
            add(base)
            nodes["pinion"] = sc.add_frame(f"{r}/pinion", show_axes=False)
            nodes["wheel"] = sc.add_frame(f"{r}/wheel", show_axes=False, position=(kin.a, 0.0, 0.0))
            for key, mesh, rgb in (("pinion", m1, PINION_RGB), ("wheel", m2, GEAR_RGB)):
                add(nodes[key])
                # no shadows: software WebGL (SwiftShader, headless) renders every shadow pass on the CPU
                add(sc.add_mesh_simple(f"{r}/{key}/body", mesh.vertices, mesh.faces, color=rgb, flat_shading=False,
                                       cast_shadow=False, receive_shadow=False))
                hls = []
                for i in range(MAX_PAIRS):
                    h = sc.add_mesh_simple(f"{r}/{key}/hl{i}", mesh.tooth_vertices, mesh.tooth_faces,
                                           color=STATE_RGB[1], flat_shading=False, visible=False,
                                           cast_shadow=False, receive_shadow=False)
                    hls.append(h)
                    add(h)
                nodes[f"{key}_hl"] = hls
            z_front = 0.5 * kin.face_width_m + 4e-4
            t1, t2, a_pt, e_pt = kin.line_of_action()
            add(sc.add_line_segments(f"{r}/loa", points=np.array([[[*t1, z_front], [*t2, z_front]]], np.float32),
                                     colors=(90, 90, 90), thickness=4e-4))
            nodes["path"] = sc.add_line_segments(
                f"{r}/path", points=np.array([[[*a_pt, z_front + 1e-4], [*e_pt, z_front + 1e-4]]], np.float32),
                colors=STATE_RGB[1], thickness=1.6e-3)
            add(nodes["path"])
            for circle, centre, radius in (("base1", (0, 0), kin.rb1), ("base2", (kin.a, 0), kin.rb2)):
                th = np.linspace(0, 2 * np.pi, 121)
                pts = np.column_stack([centre[0] + radius * np.cos(th), centre[1] + radius * np.sin(th),
                                       np.full_like(th, z_front)]).astype(np.float32)
                add(sc.add_line_segments(f"{r}/{circle}", points=np.stack([pts[:-1], pts[1:]], axis=1),
                                         colors=(150, 150, 150), thickness=2.5e-4))
            top = 1.08 * pair.gear.tip_radius_m
            add(sc.add_label(f"{r}/label_pinion", f"pinion (driver), z = {kin.z1}",
                             position=(0.0, -1.15 * pair.pinion.tip_radius_m, z_front)))
            add(sc.add_label(f"{r}/label_wheel", f"gear, z = {kin.z2}", position=(kin.a, -top, z_front)))
            # both labels off the mesh zone (they covered the teeth in contact): the line of action's beyond T2
            # along the line, the contact state above the pair, over the middle of the path of contact
            t1a, t2a = np.asarray(t1, float), np.asarray(t2, float)
            add(sc.add_label(f"{r}/label_loa", "line of action", position=(*(t2a + 0.35 * (t2a - t1a)), z_front)))
            mid_x = float(0.5 * (a_pt[0] + e_pt[0]))
            nodes["state"] = sc.add_label(f"{r}/state", STATE_TEXT[1], position=(mid_x, top, 2 * z_front))
            add(nodes["state"])
            self._nodes, self._kin = nodes, kin
            self._last_state, self._hl_cache = None, {}
        self._apply_frame(time.monotonic(), force=True)

    def set_response(self, resp) -> None:
        """Animate this point solve (a Response): its z̄ = x̄ − ē and contact state, looped over its record."""
        cycles = np.asarray(resp.tau, float) * float(resp.speed) / (2 * math.pi)
        z = np.asarray(getattr(resp, "z", None) if getattr(resp, "z", None) is not None
                       else np.asarray(resp.x) - np.asarray(resp.error), float)
        contact = np.asarray(resp.contact, np.int8) if getattr(resp, "contact", None) is not None else None
        finite = np.isfinite(z)
        if len(cycles) < 2 or not finite.all() or str(getattr(resp, "status", "")) in NOT_DATA:
            data = None  # diverged, growing without bound (not data) or empty: show the rigid mesh
        else:
            data = dict(cycles=cycles - cycles[0], z=z, contact=contact, z_mean=float(np.mean(z)),
                        span=float(cycles[-1] - cycles[0]))
        with self._lock:
            self._resp = data
        # With the animation off the view stays as it is: a scene update makes the browser render 3D frames, and
        # the GUI messages behind it (the plots) wait for those frames.

    # --- pausing while an answer is on its way ---
    def hold(self, seconds: float = HOLD_MAX_S) -> None:
        """Send no animation frame for up to ``seconds`` (a request is on its way). Under the frame lock: once
        this returns no frame is being sent, and none will be until ``resume`` or the timeout."""
        with self._lock:
            self._hold_until = max(self._hold_until, time.monotonic() + seconds)

    def resume(self, after_s: float = RESUME_AFTER_S) -> None:
        """The answer is drawn: animate again ``after_s`` from now."""
        with self._lock:
            self._hold_until = time.monotonic() + after_s

    @property
    def held(self) -> bool:
        return time.monotonic() < self._hold_until

    # --- animation ---
    def start(self) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, daemon=True, name="gear-animation")
            self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2)

    def _run(self) -> None:
        last = time.monotonic()
        while not self._stop.is_set():
            period = 1.0 / self.fps  # read each frame: a software-rendering browser's own scene runs slower
            now = time.monotonic()
            dt, last = now - last, now
            if self.animate and not self.held:  # held: the gears stand still, and resume where they stopped
                self._cycles += dt * self.rate_cycles_per_s
                try:
                    self._apply_frame(now)
                except Exception as exc:  # a frame must never kill the thread (e.g. a node removed meanwhile)
                    print(f"[dashboard] animation frame skipped: {exc!r}")
                time.sleep(max(0.0, period - (time.monotonic() - now)))
            else:
                time.sleep(min(0.1, period))

    def state_at(self, cycles: float):
        """(z̄, contact state, z̄ mean) at an animation time in mesh cycles (looping over the record)."""
        data = self._resp
        if data is None or data["span"] <= 0:
            return 0.5, 1, 0.5
        local = cycles % data["span"]
        i = min(int(np.searchsorted(data["cycles"], local)), len(data["z"]) - 1)
        state = int(data["contact"][i]) if data["contact"] is not None else (1 if data["z"][i] > 0.5 else 0)
        return float(data["z"][i]), state, data["z_mean"]

    def _apply_frame(self, now: float, *, force: bool = False) -> None:
        """Set the poses for the animation time; skipped while held unless ``force`` (a new gear pair's pose)."""
        with self._lock:
            kin, nodes = self._kin, self._nodes
            if kin is None or (not force and now < self._hold_until):
                return
            z_bar, state, z_mean = self.state_at(self._cycles)
            theta1 = kin.pinion_angle(self._cycles)
            theta2 = kin.gear_angle(theta1, z_bar, mean_z_bar=z_mean, magnification=self.magnification)
            # flash: keep a contact loss / backside impact lit for hold_s even if it is shorter in slow motion
            if state != 1:
                self._flash_state, self._flash_until = state, now + self.hold_s
            shown = state if state != 1 or now >= self._flash_until else self._flash_state
            pairs = kin.teeth_on_path(theta1, coast=shown == -1)
            ctx = self.atomic() if self.atomic is not None else _nullcontext()
            with ctx:
                nodes["pinion"].wxyz = quat_z(theta1)
                nodes["wheel"].wxyz = quat_z(theta2)
                for key, z, idx in (("pinion", kin.z1, 0), ("wheel", kin.z2, 1)):
                    for i, h in enumerate(nodes[f"{key}_hl"]):
                        on = i < len(pairs)
                        self._set(h, "visible", on)
                        if on:
                            self._set(h, "wxyz", quat_z(2 * math.pi * pairs[i][idx] / z))
                            self._set(h, "color", STATE_RGB[shown])
                if shown != self._last_state:
                    nodes["path"].colors = np.array([[STATE_RGB[shown]] * 2], np.uint8)
                    nodes["state"].text = STATE_TEXT[shown]
                    self._last_state = shown
            self.frames += 1

    def _set(self, handle, prop: str, value) -> None:
        """Assign only on change: a highlight's colour or visibility rarely changes between frames."""
        key = (id(handle), prop)
        if self._hl_cache.get(key) != value:
            setattr(handle, prop, value)
            self._hl_cache[key] = value


class _nullcontext:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False
