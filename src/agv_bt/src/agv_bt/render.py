"""``rosrun agv_bt render_tree``: print the perception tree (ASCII) and optionally write it as dot.

Needs no robot and no ROS master: the tree is built from the files in the source tree (or the
ones given) exactly as ``bt_node`` builds it.
"""
import argparse
import sys

import py_trees

from agv_bt.params import default_params_path, load_params
from agv_bt.tree import create_root
from agv_common.config import default_paths, load_robot, load_scenario


def parse_args(argv):
    paths = default_paths()
    parser = argparse.ArgumentParser(description="Print agv_bt's behaviour tree (paper Fig. 2).")
    parser.add_argument("--dot", metavar="FILE", help="also write the tree in Graphviz dot format to FILE")
    parser.add_argument("--params", default=default_params_path(), help="bt.yaml (default: the package's)")
    parser.add_argument("--scenario", default=paths["scenario"], help="scenario YAML (landmark map)")
    parser.add_argument("--robot", default=paths["robot"], help="robot hardware YAML (servo, camera)")
    return parser.parse_args(argv)


def build_root(args):
    return create_root(load_params(args.params), load_scenario(args.scenario).landmarks.items,
                       load_robot(args.robot))


def dot_text(root):
    """The tree as Graphviz dot text (py_trees' own dot rendering; needs pydot)."""
    return py_trees.display.dot_tree(root).to_string()


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    root = build_root(args)
    print(py_trees.display.ascii_tree(root))
    if args.dot:
        with open(args.dot, "w") as stream:
            stream.write(dot_text(root))
        print("dot written to %s (render: dot -Tpng %s -o tree.png)" % (args.dot, args.dot))
    return 0
