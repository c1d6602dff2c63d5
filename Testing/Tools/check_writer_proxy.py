"""Checks the ParaView writer proxy of vtkTreeGLTFWriter (ParaView/TreeRemodel.xml) against
the writer's header without ParaView: every property's command is a Set method the class
declares, numbers of elements match, default values equal the header's initialisers, and
range domains hold the header's clamps. Usage: check_writer_proxy.py TreeRemodel.xml
vtkTreeGLTFWriter.h"""
import re
import sys
import xml.etree.ElementTree as ET

xml_file, header_file = sys.argv[1], sys.argv[2]
header = open(header_file).read()
proxies = [p for p in ET.parse(xml_file).getroot().iter("WriterProxy")
           if p.get("class") == "vtkTreeGLTFWriter"]
assert len(proxies) == 1, f"{len(proxies)} writer proxies of vtkTreeGLTFWriter"
proxy = proxies[0]
factory = proxy.find("Hints/WriterFactory")
assert factory is not None and set(factory.get("extensions").split()) == {"glb", "gltf"}

# Setters the header declares: vtkSet...Macro(Name, ...) or `void SetName(`.
setters = {}
for kind, name in re.findall(r"vtkSet(\w*)Macro\((\w+)", header):
    setters["Set" + name] = kind
for name in re.findall(r"void (Set\w+)\(", header):
    setters.setdefault(name, "method")
inherited = {"SetInputConnection"}  # vtkAlgorithm's

# Member initialisers: `double Name = 0.15;`, `bool Name = false;`, `double Name[3] = { ... };`.
defaults = {}
for name, value in re.findall(r"^\s*(?:int|double|bool) (\w+) = ([^;{]+);", header, re.M):
    defaults[name] = [value.strip()]
for name, values in re.findall(r"^\s*double (\w+)\[3\] = \{([^}]*)\};", header, re.M):
    defaults[name] = [v.strip() for v in values.split(",")]


def number(text):
    return {"true": 1.0, "false": 0.0}.get(text, None) if text in ("true", "false") else float(text)


checked = 0
for prop in proxy:
    command = prop.get("command")
    if command is None:
        continue
    name = prop.get("name")
    assert command in setters or command in inherited, f"{name}: no {command} in the writer"
    if command in inherited:
        continue
    kind = setters[command]
    member = command[3:]
    count = int(prop.get("number_of_elements", "1"))
    expected_count = 3 if kind == "Vector3" else 1
    assert count == expected_count, f"{name}: {count} elements, {command} takes {expected_count}"
    if prop.tag == "StringVectorProperty":
        assert kind == "String", f"{name}: a string property on a non-string setter"
    if prop.tag == "IntVectorProperty" and prop.find("BooleanDomain") is not None:
        assert re.search(rf"bool {member} = ", header), f"{name}: boolean domain on a non-bool"
    given = prop.get("default_values")
    if given is not None and member in defaults:
        want = [number(v) for v in defaults[member]]
        got = [float(v) for v in given.split()]
        assert got == want, f"{name}: default {got}, the writer's {want}"
    clamp = re.search(rf"vtkSetClampMacro\({member}, \w+, ([-\d.e]+), ([-\d.e]+)\)", header)
    domain = prop.find("IntRangeDomain")
    if domain is None:
        domain = prop.find("DoubleRangeDomain")
    if clamp and domain is not None:
        lo, hi = float(clamp.group(1)), float(clamp.group(2))
        assert [float(domain.get("min")), float(domain.get("max"))] == [lo, hi], (
            f"{name}: range {domain.get('min')}..{domain.get('max')}, the writer clamps {lo}..{hi}")
    checked += 1
assert checked >= 6, f"only {checked} properties checked"
print(f"WRITER PROXY CONSISTENT: {checked} properties")
