"""A few lines of ELF reading (64-bit little-endian, the x86-64 FMU binaries): the
shared libraries a binary needs, its run paths and the functions it exports."""
import struct

SHT_DYNSYM, SHT_DYNAMIC = 11, 6
DT_NEEDED, DT_RPATH, DT_RUNPATH = 1, 15, 29
STT_FUNC = 2


def _sections(data):
    assert data[:4] == b"\x7fELF" and data[4] == 2 and data[5] == 1, "not a 64-bit LSB ELF"
    shoff, = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", data, 0x3A)
    for i in range(shnum):
        kind, _, _, offset, size, link, _, _, entsize = struct.unpack_from(
            "<IQQQQIIQQ", data, shoff + i * shentsize + 4)
        yield i, kind, offset, size, link, entsize


def _string(data, table_offset, at):
    end = data.index(b"\0", table_offset + at)
    return data[table_offset + at:end].decode()


def dynamic_section(path):
    """{"needed": [...], "run paths": [...]} of the binary's dynamic section."""
    data = open(path, "rb").read()
    sections = {i: s for i, *s in _sections(data)}
    out = {"needed": [], "run paths": []}
    for kind, offset, size, link, _ in sections.values():
        if kind != SHT_DYNAMIC:
            continue
        strings = sections[link][1]
        for k in range(0, size, 16):
            tag, value = struct.unpack_from("<qQ", data, offset + k)
            if tag == DT_NEEDED:
                out["needed"].append(_string(data, strings, value))
            elif tag in (DT_RPATH, DT_RUNPATH):
                out["run paths"].append(_string(data, strings, value))
    return out


def exported_functions(path):
    """Names of the functions the binary defines in its dynamic symbol table."""
    data = open(path, "rb").read()
    sections = {i: s for i, *s in _sections(data)}
    names = set()
    for kind, offset, size, link, entsize in sections.values():
        if kind != SHT_DYNSYM:
            continue
        strings = sections[link][1]
        for k in range(0, size, entsize):
            name, info, _, shndx, _, _ = struct.unpack_from("<IBBHQQ", data, offset + k)
            if shndx != 0 and info & 0xF == STT_FUNC and info >> 4 in (1, 2):  # global, weak
                names.add(_string(data, strings, name))
    return names
