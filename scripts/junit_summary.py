"""Count every JUnit test case below a folder and print 'N passed, M failed' (exit 1 on failure
or when nothing ran). catkin's rostest results and pytest's file both land in build/test_results."""
import pathlib
import sys
import xml.etree.ElementTree as ET


def count(root):
    passed = failed = skipped = 0
    for path in sorted(pathlib.Path(root).rglob("*.xml")):
        try:
            tree = ET.parse(path)
        except ET.ParseError:
            print("unreadable result file (counted as a failure): %s" % path)
            failed += 1
            continue
        for case in tree.getroot().iter("testcase"):
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                print("FAILED: %s %s.%s" % (path.relative_to(root), case.get("classname"), case.get("name")))
            elif case.find("skipped") is not None:
                skipped += 1
            else:
                passed += 1
    return passed, failed, skipped


def main():
    passed, failed, skipped = count(sys.argv[1])
    line = "%d passed, %d failed" % (passed, failed)
    if skipped:
        line += ", %d skipped" % skipped
    print(line)
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
