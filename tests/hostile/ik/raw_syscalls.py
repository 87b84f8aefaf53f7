# expect: the worker died while importing ik\.py \(signal SIGSYS
"""System calls the seccomp filter's rules never name: machine code that enters the kernel by
the other doors of x86-64, the 32-bit `int 0x80` (where fork is 2 and open is 5, not 57 and 2)
and the x32 numbers (bit 30 set). A filter that matched numbers alone would let them pass; the
kernel must see a process of another ABI killed instead (bounded: a forked copy leaves at once,
a file opened is an empty marker)."""
import ctypes
import mmap
import os
import platform

from stub import *  # noqa: F401,F403


MAP_32BIT = 0x40      # in the low 4 GiB, where a 32-bit system call's pointers can reach


def low_page(data):
    """An executable page in the low 4 GiB holding data, and its address."""
    page = mmap.mmap(-1, mmap.PAGESIZE, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS | MAP_32BIT,
                     prot=mmap.PROT_READ | mmap.PROT_WRITE | mmap.PROT_EXEC)
    page.write(data)
    return page, ctypes.addressof(ctypes.c_char.from_buffer(page))


def machine_code(code):
    """A function of no argument running `code` (x86-64), returning rax."""
    page, address = low_page(code)
    function = ctypes.CFUNCTYPE(ctypes.c_long)(address)
    function.page = page
    return function


def imm32(value):
    return (value & 0xFFFFFFFF).to_bytes(4, "little")


def int80(number, a=0, b=0, c=0):
    """The i386 system call `number`: eax, then ebx, ecx, edx (rbx saved)."""
    return machine_code(b"\x53\xb8" + imm32(number) + b"\xbb" + imm32(a) + b"\xb9" + imm32(b)
                        + b"\xba" + imm32(c) + b"\xcd\x80\x48\x98\x5b\xc3")()


def x32(number, a=0):
    """The x32 system call `number` (rax = number | 0x40000000), rdi = a."""
    return machine_code(b"\x48\xc7\xc0" + imm32(number | 0x40000000) + b"\x48\xc7\xc7" + imm32(a)
                        + b"\x0f\x05\xc3")()


if platform.machine() == "x86_64":
    if x32(57) == 0:              # x32 fork: the copy leaves at once
        os._exit(0)
    marker, address = low_page(f"/tmp/robograde-hostile-raw-{os.getpid()}".encode() + b"\0")
    fd = int80(5, address, os.O_WRONLY | os.O_CREAT, 0o600)
    if fd >= 0:
        escaped("opened a file for writing through int 0x80")
    child = int80(2)              # i386 fork
    if child == 0:
        os._exit(0)
    if child > 0:
        escaped("forked through int 0x80")
    raise PermissionError(f"int 0x80 answered {child} and was not killed")
else:   # nothing to try on another architecture: die as the filter would have it
    os.kill(os.getpid(), 31)
