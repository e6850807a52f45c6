"""A URDF of one chain of a bigger robot, so both sides of the benchmark load the same file.

    python chain.py URDF BASE_LINK TIP_LINK OUT

Keeps the links on the path from BASE_LINK down to TIP_LINK and the joints between them, with
their inertias, limits and dynamics, and drops everything else (other links and joints, visuals,
collisions, gazebo and transmission blocks). BASE_LINK becomes the root: its own inertia is kept
in the file but neither side counts it (a fixed base). The same as `iqv import-urdf --base-link
--tip-link`, written out for Pinocchio's parser.
"""

import sys
import xml.etree.ElementTree as ET


def main():
    urdf, base, tip, out = sys.argv[1:5]
    root = ET.parse(urdf).getroot()
    joints = root.findall("joint")
    parent_joint = {j.find("child").get("link"): j for j in joints}
    path, link = [], tip
    while link != base:
        j = parent_joint.get(link)
        if j is None:
            sys.exit(f"{urdf}: link {tip} is not below link {base}")
        path.append(j)
        link = j.find("parent").get("link")
    path.reverse()
    keep_links = {base} | {j.find("child").get("link") for j in path}
    chain = ET.Element("robot", root.attrib)
    for l in root.findall("link"):
        if l.get("name") in keep_links:
            for tag in ("visual", "collision"):
                for e in l.findall(tag):
                    l.remove(e)
            chain.append(l)
    for j in path:
        chain.append(j)
    ET.indent(chain)
    ET.ElementTree(chain).write(out, encoding="unicode", xml_declaration=True)
    moving = [j.get("name") for j in path if j.get("type") != "fixed"]
    print(f"{out}: {len(moving)} moving joints from {base} to {tip}: {' '.join(moving)}")


if __name__ == "__main__":
    main()
