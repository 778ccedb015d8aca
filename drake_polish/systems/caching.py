"""DeclareCachedValue: a Python value computed once per change of its prerequisites."""

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import ValueProducer


class CachedValue:
    """A cache entry of a system holding any Python object: call it with a context."""

    def __init__(self, entry):
        self._entry = entry

    def __call__(self, context):
        return self._entry.Eval(context)

    def ticket(self):
        """The dependency ticket of this entry (for ports or entries computed from it)."""
        return self._entry.ticket()


def DeclareCachedValue(system, description, compute, prerequisites) -> CachedValue:
    """Declares a cache entry holding compute(context) (any Python object).

    Several output ports of one system often need the same intermediate result at a tick;
    Drake's cache computes it once, and again only when one of `prerequisites` (dependency
    tickets) changes.
    """
    def calc(context, value):
        value.set_value(compute(context))

    entry = system.DeclareCacheEntry(
        description, ValueProducer(allocate=lambda: AbstractValue.Make(object()), calc=calc),
        prerequisites)
    return CachedValue(entry)
