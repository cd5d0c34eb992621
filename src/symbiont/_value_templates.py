"""The compiled methods of ``symbiont.values``' value classes, written out (start-up, issue 9).

``@frozen`` writes ``__init__``, ``__eq__`` and ``__hash__`` for each shape of fields from a
template (``values._source``); compiling them at run time was 7 M of ``symbiont plan``'s
167 M instructions. The templates of the shapes that the value classes of ``language/``,
``planning/``, ``job.py`` and ``limits.py`` have are written here, compiled with this module
as any module is, and found by ``values.shape_key``; a shape not written here is compiled at
run time as before. ``tests/test_values.py`` checks that each function here is the code of
its template and that ``symbiont plan`` compiles none.
"""
# fmt: off
# ruff: noqa: E501, F821
# mypy: ignore-errors

WRITTEN = {}

def __init__(self, _f0_, _f1_):
    _set(self, '_f0_', _factory_0() if _f0_ is _FACTORY else _f0_)
    _set(self, '_f1_', _factory_1() if _f1_ is _FACTORY else _f1_)
WRITTEN['1011.1011/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,) == (other._f0_,other._f1_,)
    return NotImplemented
WRITTEN['1011.1011/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,))
WRITTEN['1011.1011/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_, _f4_, _f5_, _f6_, _f7_, _f8_, _f9_, _f10_, _f11_, _f12_, _f13_, _f14_, _f15_, _f16_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
    _set(self, '_f4_', _f4_)
    _set(self, '_f5_', _f5_)
    _set(self, '_f6_', _f6_)
    _set(self, '_f7_', _f7_)
    _set(self, '_f8_', _f8_)
    _set(self, '_f9_', _f9_)
    _set(self, '_f10_', _f10_)
    _set(self, '_f11_', _f11_)
    _set(self, '_f12_', _f12_)
    _set(self, '_f13_', _f13_)
    _set(self, '_f14_', _f14_)
    _set(self, '_f15_', _f15_)
    _set(self, '_f16_', _f16_)
WRITTEN['1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,self._f5_,self._f6_,self._f7_,self._f8_,self._f9_,self._f10_,self._f11_,self._f12_,self._f13_,self._f14_,self._f15_,self._f16_,) == (other._f0_,other._f1_,other._f2_,other._f3_,other._f4_,other._f5_,other._f6_,other._f7_,other._f8_,other._f9_,other._f10_,other._f11_,other._f12_,other._f13_,other._f14_,other._f15_,other._f16_,)
    return NotImplemented
WRITTEN['1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,self._f5_,self._f6_,self._f7_,self._f8_,self._f9_,self._f10_,self._f11_,self._f12_,self._f13_,self._f14_,self._f15_,self._f16_,))
WRITTEN['1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
WRITTEN['1101.1101.1101.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,) == (other._f0_,other._f1_,other._f2_,other._f3_,)
    return NotImplemented
WRITTEN['1101.1101.1101.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,))
WRITTEN['1101.1101.1101.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
WRITTEN['1101.1101.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,) == (other._f0_,other._f1_,other._f2_,)
    return NotImplemented
WRITTEN['1101.1101.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,))
WRITTEN['1101.1101.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_):
    _set(self, '_f0_', _f0_)
    self.__post_init__()
WRITTEN['1111.0110/111/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,) == (other._f0_,)
    return NotImplemented
WRITTEN['1111.0110/111/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,))
WRITTEN['1111.0110/111/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _dflt_2)
WRITTEN['1111.1101.0100/000/__init__'] = __init__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
    self.__post_init__()
WRITTEN['1111.1101.1101.1100.0110/110/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,) == (other._f0_,other._f1_,other._f2_,)
    return NotImplemented
WRITTEN['1111.1101.1101.1100.0110/110/__eq__'] = __eq__.__code__

def __init__(self, _f0_, _f1_, _f2_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
WRITTEN['1111.1101.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,) == (other._f0_,other._f1_,other._f2_,)
    return NotImplemented
WRITTEN['1111.1101.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,))
WRITTEN['1111.1101.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
WRITTEN['1111.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,) == (other._f0_,other._f1_,)
    return NotImplemented
WRITTEN['1111.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,))
WRITTEN['1111.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
WRITTEN['1111.1111.1101.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,) == (other._f0_,other._f1_,other._f2_,other._f3_,)
    return NotImplemented
WRITTEN['1111.1111.1101.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,))
WRITTEN['1111.1111.1101.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_, _f4_, _f5_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _factory_3() if _f3_ is _FACTORY else _f3_)
    _set(self, '_f4_', _f4_)
    _set(self, '_f5_', _f5_)
WRITTEN['1111.1111.1111.1011.1101.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,self._f5_,) == (other._f0_,other._f1_,other._f2_,other._f3_,other._f4_,other._f5_,)
    return NotImplemented
WRITTEN['1111.1111.1111.1011.1101.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,self._f5_,))
WRITTEN['1111.1111.1111.1011.1101.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_, _f4_, _f5_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
    _set(self, '_f4_', _f4_)
    _set(self, '_f5_', _f5_)
WRITTEN['1111.1111.1111.1101.1101.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,self._f5_,) == (other._f0_,other._f1_,other._f2_,other._f3_,other._f4_,other._f5_,)
    return NotImplemented
WRITTEN['1111.1111.1111.1101.1101.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,self._f5_,))
WRITTEN['1111.1111.1111.1101.1101.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
WRITTEN['1111.1111.1111.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,) == (other._f0_,other._f1_,other._f2_,other._f3_,)
    return NotImplemented
WRITTEN['1111.1111.1111.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,))
WRITTEN['1111.1111.1111.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_, _f4_, _f5_, _f6_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
    _set(self, '_f4_', _f4_)
    _set(self, '_f5_', _f5_)
    _set(self, '_f6_', _f6_)
WRITTEN['1111.1111.1111.1111.1101.1101.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,self._f5_,self._f6_,) == (other._f0_,other._f1_,other._f2_,other._f3_,other._f4_,other._f5_,other._f6_,)
    return NotImplemented
WRITTEN['1111.1111.1111.1111.1101.1101.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,self._f5_,self._f6_,))
WRITTEN['1111.1111.1111.1111.1101.1101.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_, _f4_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
    _set(self, '_f4_', _f4_)
WRITTEN['1111.1111.1111.1111.1101/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,) == (other._f0_,other._f1_,other._f2_,other._f3_,other._f4_,)
    return NotImplemented
WRITTEN['1111.1111.1111.1111.1101/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,))
WRITTEN['1111.1111.1111.1111.1101/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_, _f4_, _f5_, _f6_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
    _set(self, '_f4_', _f4_)
    _set(self, '_f5_', _f5_)
    _set(self, '_f6_', _f6_)
WRITTEN['1111.1111.1111.1111.1111.1100.1100/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,) == (other._f0_,other._f1_,other._f2_,other._f3_,other._f4_,)
    return NotImplemented
WRITTEN['1111.1111.1111.1111.1111.1100.1100/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,))
WRITTEN['1111.1111.1111.1111.1111.1100.1100/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_, _f4_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
    _set(self, '_f4_', _f4_)
WRITTEN['1111.1111.1111.1111.1111/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,) == (other._f0_,other._f1_,other._f2_,other._f3_,other._f4_,)
    return NotImplemented
WRITTEN['1111.1111.1111.1111.1111/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,self._f4_,))
WRITTEN['1111.1111.1111.1111.1111/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_, _f3_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
    _set(self, '_f3_', _f3_)
WRITTEN['1111.1111.1111.1111/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,self._f3_,) == (other._f0_,other._f1_,other._f2_,other._f3_,)
    return NotImplemented
WRITTEN['1111.1111.1111.1111/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,self._f3_,))
WRITTEN['1111.1111.1111.1111/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_, _f2_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
    _set(self, '_f2_', _f2_)
WRITTEN['1111.1111.1111/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,self._f2_,) == (other._f0_,other._f1_,other._f2_,)
    return NotImplemented
WRITTEN['1111.1111.1111/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,self._f2_,))
WRITTEN['1111.1111.1111/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_, _f1_):
    _set(self, '_f0_', _f0_)
    _set(self, '_f1_', _f1_)
WRITTEN['1111.1111/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,self._f1_,) == (other._f0_,other._f1_,)
    return NotImplemented
WRITTEN['1111.1111/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,self._f1_,))
WRITTEN['1111.1111/011/__hash__'] = __hash__.__code__

def __init__(self, _f0_):
    _set(self, '_f0_', _f0_)
WRITTEN['1111/011/__init__'] = __init__.__code__

def __eq__(self, other):
    if other.__class__ is self.__class__:
      return (self._f0_,) == (other._f0_,)
    return NotImplemented
WRITTEN['1111/011/__eq__'] = __eq__.__code__

def __hash__(self):
    return hash((self._f0_,))
WRITTEN['1111/011/__hash__'] = __hash__.__code__
