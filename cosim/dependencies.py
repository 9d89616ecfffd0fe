"""Direct feed-through between units: the Gauss-Seidel order it implies and the algebraic loops it forms.

Plain data in, plain data out. Per unit, `{output: inputs}`: the inputs each output depends on directly
at a communication point, i.e. whose new value changes the output without a doStep (FMI 2.0, section
2.2.8, `dependencies` of ModelStructure/Outputs). Connections are (source unit, output, destination
unit, input) tuples.

A connection a.y -> b.u is a feed-through edge when some output of b depends on u: b's outputs after
its step are then right only if a has stepped first. The order is a topological order of these edges,
ties in scenario order. A cycle of connections and feed-through through variables (a.y -> b.u, u feeds
b.z, b.z -> a.v, v feeds a.y) is an algebraic loop, which this master does not iterate.

The same edges say which units to refresh at the end of a step (`refresh_plan`): a unit with an output
that depends directly on a connected input shows, until its inputs are set again, that output at the
inputs it stepped with, not at the step's end; setting them from the end-of-step outputs of its
sources makes every output read at a communication point belong to that instant.
"""
import heapq


class OrderError(ValueError):
    """No unit order satisfies every feed-through edge."""


class AlgebraicLoop(OrderError):
    """A cycle of connections and direct feed-through; `loop` holds its (unit, variable) nodes."""

    def __init__(self, message, loop):
        super().__init__(message)
        self.loop = loop


def from_model_description(md):
    """`{output: inputs}` of an FMI 2.0 model description as fmpy reads it (`fmpy.read_model_description`).

    An Unknown without `dependencies` depends on every input, an empty one on none (FMI 2.0, section
    2.2.8); knowns other than inputs (states, time) do not matter between units.
    """
    inputs = tuple(v.name for v in md.modelVariables if v.causality == "input")
    declared = {u.variable.name: u.dependencies for u in md.outputs}
    result = {}
    for var in md.modelVariables:
        if var.causality == "output":
            known = declared.get(var.name)
            result[var.name] = inputs if known is None else tuple(v.name for v in known if v.causality == "input")
    return result


def links(connections):
    """The (source unit, output, destination unit, input) tuples of the master's connections."""
    return [(c.src, c.src_var.name, c.dst, c.dst_var.name) for c in connections]


def declared(units):
    """`{unit: {output: inputs}}` of the master's units (cosim/units/base.py `Variable.depends_on`): an
    output that declares none depends on every input."""
    result = {}
    for name, unit in units.items():
        inputs = tuple(v.name for v in unit.variables.values() if v.causality == "input")
        result[name] = {v.name: inputs if v.depends_on is None else v.depends_on
                        for v in unit.variables.values() if v.causality == "output"}
    return result


def fed_through(dependencies, connections):
    """`{unit: outputs}`: the outputs that depend directly on a connected input of their unit."""
    connected = {(dst, input_) for _, _, dst, input_ in connections}
    result = {}
    for unit, outputs in dependencies.items():
        names = [out for out, inputs in outputs.items() if any((unit, i) in connected for i in inputs)]
        if names:
            result[unit] = names
    return result


def refresh_plan(units, dependencies, connections):
    """[(unit, its source units)] of the `units` with an output fed through from a connected input, each
    after the refreshed units that feed it (ties in `units` order; within an algebraic loop, which only a
    Jacobi scheme runs, in `units` order: one pass)."""
    refreshed = [name for name in units if name in fed_through(dependencies, connections)]
    inner = [c for c in connections if c[0] in refreshed and c[2] in refreshed]
    try:
        ordered = gauss_seidel_order(refreshed, dependencies, inner)
    except OrderError:
        ordered = refreshed
    return [(name, tuple(dict.fromkeys(src for src, _, dst, _ in connections if dst == name and src != name)))
            for name in ordered]


def gauss_seidel_order(units, dependencies, connections):
    """The units (names, in scenario order) in an order where each unit steps after the units whose
    outputs it feeds through, ties in scenario order; `AlgebraicLoop` or `OrderError` when there is none.
    """
    feeds = {}                                   # (unit, input) -> the unit's outputs that depend on it
    for unit, outputs in dependencies.items():
        for output, inputs in outputs.items():
            for name in inputs:
                feeds.setdefault((unit, name), []).append(output)
    loop = _variable_loop(connections, feeds)
    if loop:
        raise AlgebraicLoop(_describe_loop(loop), loop)
    rank = {name: index for index, name in enumerate(units)}
    after = {name: {} for name in units}         # unit -> {later unit: the connection that orders them}
    for src, output, dst, input_ in connections:
        if src != dst and (dst, input_) in feeds:
            after[src].setdefault(dst, (src, output, dst, input_))
    waiting = {name: 0 for name in units}
    for later in after.values():
        for dst in later:
            waiting[dst] += 1
    ready = [rank[name] for name in units if waiting[name] == 0]
    heapq.heapify(ready)
    order = []
    while ready:
        name = units[heapq.heappop(ready)]
        order.append(name)
        for dst in after[name]:
            waiting[dst] -= 1
            if waiting[dst] == 0:
                heapq.heappush(ready, rank[dst])
    if len(order) < len(units):
        remaining = [name for name in units if name not in order]
        raise OrderError(_describe_unit_cycle(_unit_cycle(after, remaining), after, feeds))
    return order


def _variable_loop(connections, feeds):
    """The first cycle of connections and feed-through, as [(unit, output), (unit, input), ...], or [].

    Nodes are ("out" | "in", unit, variable); the cycle returned starts at an output and ends before
    it comes back.
    """
    edges = {}
    for src, output, dst, input_ in connections:
        edges.setdefault(("out", src, output), []).append(("in", dst, input_))
    for (unit, input_), outputs in feeds.items():
        edges.setdefault(("in", unit, input_), []).extend(("out", unit, output) for output in outputs)
    state = {}                                   # node -> 1 while on the current path, 2 when done
    for start in edges:
        if start in state:
            continue
        path, stack = [start], [iter(edges[start])]
        state[start] = 1
        while stack:
            node = next(stack[-1], None)
            if node is None:
                state[path.pop()] = 2
                stack.pop()
            elif state.get(node) == 1:
                cycle = path[path.index(node):]
                first = next(i for i, (kind, _, _) in enumerate(cycle) if kind == "out")
                return [(unit, name) for _, unit, name in cycle[first:] + cycle[:first]]
            elif node not in state:
                state[node] = 1
                path.append(node)
                stack.append(iter(edges.get(node, ())))
    return []


def _describe_loop(loop):
    """'a.y -> b.u => b.z -> a.v => a.y' (outputs and inputs alternate, from an output) and its units."""
    names = [f"{unit}.{name}" for unit, name in loop + loop[:1]]
    text = names[0] + "".join(f" {'->' if i % 2 == 0 else '=>'} {name}" for i, name in enumerate(names[1:]))
    units = ", ".join(dict.fromkeys(unit for unit, _ in loop))
    return (f"algebraic loop through {units}: {text} (-> a connection, => an output that depends "
            "directly on that input)")


def _unit_cycle(after, remaining):
    """A cycle of feed-through edges among the units left unordered, as [unit, ..., the first unit].

    Each of them waits for another one of them, so walking back along the edges closes a cycle.
    """
    path = [remaining[0]]
    while True:
        before = next(src for src in remaining if path[-1] in after[src])
        if before in path:
            return (path[path.index(before):] + [before])[::-1]
        path.append(before)


def _describe_unit_cycle(cycle, after, feeds):
    """Each edge of a unit cycle with the connection and the output that order it."""
    links = []
    for src, dst in zip(cycle, cycle[1:]):
        _, output, _, input_ = after[src][dst]
        links.append(f"{src} before {dst} ({src}.{output} -> {dst}.{input_}, on which {dst}."
                     f"{feeds[dst, input_][0]} depends directly)")
    return ("no unit order gives every unit the current outputs it feeds through (there is no algebraic "
            "loop): " + "; ".join(links))
