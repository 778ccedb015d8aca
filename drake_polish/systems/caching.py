"""DeclareCachedValue: a Python value computed once per change of its prerequisites."""

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import ValueProducer


def DeclareCachedValue(system, description, compute, prerequisites):
    """Declares a cache entry holding compute(context) (any Python object).

    Several output ports of one system often need the same intermediate result at a tick;
    Drake's cache computes it once, and again only when one of `prerequisites` (dependency
    tickets) changes. Returns a function context -> value.
    """
    def calc(context, value):
        value.set_value(compute(context))

    entry = system.DeclareCacheEntry(
        description, ValueProducer(allocate=lambda: AbstractValue.Make(object()), calc=calc),
        prerequisites)
    return entry.Eval
