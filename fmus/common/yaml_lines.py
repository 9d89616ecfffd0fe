"""Where a key of a YAML file read by ruamel.yaml's round-trip loader stands: the line a data file's or a
scenario's error names. The round-trip nodes are recognised by their line records (`lc`), so that this
module imports no ruamel.yaml: a plain tree (a data file's JSON twin inside an FMU) has no lines."""


def key_line(tree, keys):
    """The line (1-based) of the deepest key of `keys` (mapping keys and sequence indices) found in the
    round-trip `tree`, or None when not even the first is there (or the tree is plain)."""
    node, line = tree, None
    for key in keys:
        lines = getattr(node, "lc", None)
        if lines is None:
            break
        if isinstance(node, dict) and key in node:
            line = lines.key(key)[0] + 1
            node = node[key]
        elif isinstance(node, list) and isinstance(key, int) and 0 <= key < len(node):
            line = lines.item(key)[0] + 1
            node = node[key]
        else:
            break
    return line
