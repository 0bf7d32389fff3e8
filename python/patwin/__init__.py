"""patwin: a digital twin of a six-axis MOTOMAN YR-UPJ3 arm, stepped from Python.

``Sim(scenario, realism=None, out=None, duration=None, signals=None)`` is patwin's step API
(the Rust ``patwin::sim::Sim``): ``sensed()``, ``step(currents, signals)``,
``step_n(n, currents, signals)``, ``step()``, ``truth()``, ``contact()``, ``nominal()``,
``gravity(theta)``, ``mass_matrix_diagonal(theta)``, ``summary()``, ``close()``;
``with Sim(...) as sim:`` closes it. ``signals`` is a list of ``(name, unit)`` the caller's
controller records as the topic ``/signals``. ``summarize(path)`` reads a recording's summary
and ``read_topic(path, topic)`` one of its topics as numpy arrays. Errors of a scenario raise
``ScenarioError`` (a ``ValueError``).
"""

from ._patwin import ScenarioError, Sim, read_topic, summarize

__all__ = ["Sim", "ScenarioError", "read_topic", "summarize"]
