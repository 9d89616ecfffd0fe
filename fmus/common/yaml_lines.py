"""Where a key of a YAML file read by ruamel.yaml's round-trip loader stands: the line a data file's or a
scenario's error names."""
from ruamel.yaml.comments import CommentedMap, CommentedSeq


def key_line(tree, keys):
    """The line (1-based) of the deepest key of `keys` (mapping keys and sequence indices) found in the
    round-trip `tree`, or None when not even the first is there."""
    node, line = tree, None
    for key in keys:
        if isinstance(node, CommentedMap) and key in node:
            line = node.lc.key(key)[0] + 1
            node = node[key]
        elif isinstance(node, CommentedSeq) and isinstance(key, int) and 0 <= key < len(node):
            line = node.lc.item(key)[0] + 1
            node = node[key]
        else:
            break
    return line
