"""A stand-in for viser's GUI API, the 3D view and the solver lanes, to test a Session without a browser or server.

Only what the dashboard's panels call is here. Assigning ``handle.value`` from Python runs the handle's callbacks
with ``event.client = None``, as viser does; :meth:`FakeInput.user_sets` is what a browser's change does (the
callbacks see a client).
"""
from __future__ import annotations

import contextlib
import itertools
import threading
from types import SimpleNamespace

_uuids = itertools.count(1)


class FakeHandle:
    def __init__(self, label: str = "", **props):
        self.label = label
        self.visible, self.disabled = props.pop("visible", True), False
        self.__dict__.update(props)
        self._impl = SimpleNamespace(uuid=f"uuid-{next(_uuids)}", label=label)


class FakeInput(FakeHandle):
    def __init__(self, label: str, value, **props):
        super().__init__(label, **props)
        self._value = value
        self._callbacks: list = []

    @property
    def value(self):
        return self._value

    @value.setter
    def value(self, v) -> None:  # programmatic: callbacks see no client
        self._value = v
        self._fire(None)

    def on_update(self, fn):
        self._callbacks.append(fn)
        return fn

    on_click = on_update

    def user_sets(self, value, client) -> None:
        """What a browser's change does (viser sets the value, then runs the callbacks in its thread pool)."""
        self._value = value
        self._fire(client)

    def user_clicks(self, client) -> None:
        self._fire(client)

    def _fire(self, client) -> None:
        for fn in list(self._callbacks):
            fn(SimpleNamespace(client=client, target=self))


class FakeGui:
    """Records every widget by label (labels are unique in one dashboard GUI except the two speed pickers)."""

    def __init__(self):
        self.inputs: dict[str, list[FakeInput]] = {}
        self.markdowns: list[FakeHandle] = []
        self.plots: list[FakeHandle] = []
        self.htmls: list[FakeHandle] = []

    def _input(self, label, value, **props) -> FakeInput:
        h = FakeInput(label, value, **props)
        self.inputs.setdefault(label, []).append(h)
        return h

    def input(self, label: str, index: int = 0) -> FakeInput:
        return self.inputs[label][index]

    @contextlib.contextmanager
    def add_folder(self, label, expand_by_default=True, **kw):
        yield

    def add_slider(self, label, min, max, step, initial_value, hint=None, **kw):
        return self._input(label, initial_value, min=min, max=max, step=step)

    def add_number(self, label, initial_value, step=None, hint=None, **kw):
        return self._input(label, initial_value, step=step)

    def add_checkbox(self, label, initial_value, hint=None, **kw):
        return self._input(label, initial_value)

    def add_dropdown(self, label, options, initial_value=None, hint=None, **kw):
        return self._input(label, initial_value, options=tuple(options))

    def add_button(self, label, hint=None, **kw):
        return self._input(label, None)

    def add_text(self, label, initial_value, hint=None, **kw):
        return self._input(label, initial_value)

    def add_upload_button(self, label, hint=None, **kw):
        return self._input(label, None)

    def add_markdown(self, content, **kw):
        h = FakeHandle(content=content)
        self.markdowns.append(h)
        return h

    def add_html(self, content, **kw):
        h = FakeHandle(content=content)
        self.htmls.append(h)
        return h

    def add_progress_bar(self, value, animated=False, visible=True, **kw):
        return FakeHandle(value=value, visible=visible)

    def add_plotly(self, figure, aspect=1.0, config=None, **kw):
        h = FakeHandle(figure=figure)
        self.plots.append(h)
        return h

    def add_panel(self):
        return _FakePanel()


class _FakePanel:
    @contextlib.contextmanager
    def add_tab(self, label, icon=None):
        yield

    def dock_right(self):
        pass

    def dock_below(self, other):
        pass

    def set_width(self, w):
        pass


class FakeGears:
    """The 3D view's interface (dashboard.scene3d.GearScene) without a scene."""

    def __init__(self):
        self.animate, self.rate_cycles_per_s, self.magnification = True, 0.5, 20.0
        self.pairs, self.responses = [], []
        self.running = False
        self.held = False  # GearScene.hold() until resume()
        self.holds = 0

    def set_pair(self, pair):
        self.pairs.append(pair)

    def set_response(self, resp):
        self.responses.append(resp)

    def start(self):
        self.running = True

    def hold(self, seconds=5.0):
        self.held, self.holds = True, self.holds + 1

    def resume(self, after_s=0.5):
        self.held = False

    def stop(self):
        self.running = False


class FakeLane:
    """A solver lane that records what it is asked; the test answers with :meth:`answer`."""

    def __init__(self, on_event):
        self.on_event = on_event
        self.jobs: list[tuple[int, str, object]] = []  # (gen, fn, request)
        self.cancels = 0
        self._gen = 0
        self._lock = threading.Lock()

    @property
    def latest_gen(self) -> int:
        return self._gen

    def submit(self, fn, request, key=None) -> int:
        with self._lock:
            self._gen += 1
            self.jobs.append((self._gen, fn, request))
            return self._gen

    def cancel(self) -> int:
        with self._lock:
            self._gen += 1
            self.cancels += 1
            return self._gen

    def answer(self, gen: int, result, kind: str = "result", **kw) -> None:
        """The lane's event for job `gen`: its result (kind "partial": an early answer of a job that refines)."""
        from dashboard.worker import Event

        self.on_event(Event(kind, gen=gen, result=result, stale=gen != self._gen, **kw))


class FakeClient:
    def __init__(self, client_id: int = 1):
        self.client_id = client_id
        self.downloads: list[tuple[str, bytes]] = []

    def send_file_download(self, filename, content, save_immediately=False):
        self.downloads.append((filename, content))
