"""patwin: a digital twin of a six-axis MOTOMAN YR-UPJ3 arm, stepped from Python.

``Sim(scenario, realism=None, out=None, duration=None)`` is patwin's step API (the Rust
``patwin::sim::Sim``): ``sensed()``, ``step(currents)``, ``step_n(n, currents)``, ``step()``,
``truth()``, ``contact()``, ``nominal()``, ``gravity(theta)``, ``mass_matrix_diagonal(theta)``,
``summary()``, ``close()``; ``with Sim(...) as sim:`` closes it. ``summarize(path)`` reads a
recording's summary. Errors of a scenario raise ``ScenarioError`` (a ``ValueError``).
"""

from ._patwin import ScenarioError, Sim, summarize

__all__ = ["Sim", "ScenarioError", "summarize"]
