"""Parameter trees to and from bytes in flax's msgpack format (``policy.msgpack``, checkpoints).

The format is ``flax.serialization``'s (version 0.12), written here with ``msgpack`` alone so that
the product needs no flax: files written with flax read here, and files written here read in
flax (``flax.serialization.from_bytes``), byte for byte the same as flax writes them.

A tree becomes a "state dict" first: dicts keep their (string) keys, named tuples become dicts
of their fields, lists and tuples dicts of ``"0"``, ``"1"``, ...; anything else is a leaf.
msgpack then writes arrays (numpy or JAX) as extension type 1, whose data is the msgpack of
``(shape, dtype name, C-order bytes)``, numpy scalars the same way as type 3, and Python scalars,
strings and ``None`` natively. Reading restores the state dict into the structure of a template
(:func:`from_bytes`); the leaves come back as read-only numpy arrays, as in flax.

Not supported (never written by this project): flax's chunking of arrays over 1 GiB, complex
numbers, bfloat16, and flax's own types (``FrozenDict``, ``struct.dataclass``).
"""

from __future__ import annotations

from typing import Any

import jax
import msgpack
import numpy as np

_NDARRAY, _NPSCALAR = 1, 3  # flax's msgpack extension types


def _is_namedtuple(x: Any) -> bool:
    return isinstance(x, tuple) and hasattr(x, "_fields")


def to_state_dict(tree: Any) -> Any:
    """``flax.serialization.to_state_dict`` of a tree of dicts, lists, tuples and named tuples."""
    # Exact types, as flax's registry looks them up: a dict subclass would be a leaf there.
    if _is_namedtuple(tree):
        return {name: to_state_dict(getattr(tree, name)) for name in tree._fields}
    if type(tree) is dict:
        return {str(k): to_state_dict(v) for k, v in tree.items()}
    if type(tree) in (list, tuple):
        return {str(i): to_state_dict(v) for i, v in enumerate(tree)}
    return tree


def from_state_dict(template: Any, state: Any, path: str = "") -> Any:
    """``flax.serialization.from_state_dict``: ``state``'s leaves in ``template``'s structure.

    Only the structure of ``template`` is used (its leaves' values, shapes and dtypes are not).
    A state dict may hold more dict keys than the template (ignored, as in flax), not fewer.
    """
    if _is_namedtuple(template):
        if set(state) != set(template._fields):
            raise ValueError(f"fields {sorted(state)} do not match {sorted(template._fields)} at {path or '/'}")
        return type(template)(**{k: from_state_dict(getattr(template, k), state[k], f"{path}/{k}")
                                 for k in template._fields})
    if type(template) is dict:
        missing = {str(k) for k in template} - set(state)
        if missing:
            raise ValueError(f"keys {sorted(missing)} are missing at {path or '/'}")
        return {k: from_state_dict(v, state[str(k)], f"{path}/{k}") for k, v in template.items()}
    if type(template) in (list, tuple):
        if len(state) != len(template):
            raise ValueError(f"{len(state)} items where {len(template)} are expected at {path or '/'}")
        items = [from_state_dict(v, state[str(i)], f"{path}/{i}") for i, v in enumerate(template)]
        return items if type(template) is list else tuple(items)
    return state


def _array_bytes(x: np.ndarray) -> bytes:
    if x.dtype.hasobject or x.dtype.isalignedstruct:
        raise ValueError(f"cannot serialize an array of dtype {x.dtype}")
    return msgpack.packb((x.shape, x.dtype.name, x.tobytes("C")), use_bin_type=True)


def _pack_leaf(x: Any) -> Any:
    if isinstance(x, (np.ndarray, jax.Array)):
        return msgpack.ExtType(_NDARRAY, _array_bytes(np.asarray(x)))
    if isinstance(x, np.generic):
        return msgpack.ExtType(_NPSCALAR, _array_bytes(np.asarray(x)))
    raise TypeError(f"cannot serialize {type(x).__name__}")


def _array_from_bytes(data: bytes) -> np.ndarray:
    shape, dtype_name, buffer = msgpack.unpackb(data, raw=True)
    return np.frombuffer(buffer, dtype=np.dtype(dtype_name.decode())).reshape(shape, order="C")


def _unpack_ext(code: int, data: bytes) -> Any:
    if code == _NDARRAY:
        return _array_from_bytes(data)
    if code == _NPSCALAR:
        return _array_from_bytes(data)[()]
    raise ValueError(f"unsupported msgpack extension type {code}")


def to_bytes(tree: Any) -> bytes:
    """The msgpack bytes of ``tree``, as ``flax.serialization.to_bytes`` writes them."""
    return msgpack.packb(to_state_dict(tree), default=_pack_leaf, strict_types=True)


def msgpack_restore(data: bytes) -> Any:
    """The state dict of msgpack ``data`` (nested dicts; arrays as numpy), without a template."""
    return msgpack.unpackb(data, ext_hook=_unpack_ext, raw=False, strict_map_key=False)


def from_bytes(template: Any, data: bytes) -> Any:
    """The tree of msgpack ``data`` in the structure of ``template`` (``flax.serialization.from_bytes``)."""
    return from_state_dict(template, msgpack_restore(data))


def check_like(template: Any, tree: Any, what: str = "checkpoint") -> None:
    """Raise ValueError unless every array leaf of ``tree`` has the shape and dtype of ``template``'s.

    :func:`from_bytes` keeps flax's rule of using only the template's structure; a learner
    restoring its state checks the leaves too, so that a checkpoint of other networks (another
    ``--agent.network.encoder-channels``, say) is an error when it is read, not a reshape failure mid-episode.
    """
    leaves = jax.tree_util.tree_leaves_with_path(template)
    got = jax.tree_util.tree_leaves(tree)
    for (path, want), have in zip(leaves, got, strict=True):
        if not hasattr(want, "shape"):
            continue
        if np.shape(have) != tuple(want.shape) or np.asarray(have).dtype != np.dtype(want.dtype):
            raise ValueError(
                f"the {what}'s {jax.tree_util.keystr(path)} is {np.asarray(have).dtype}{list(np.shape(have))}, "
                f"this run's is {np.dtype(want.dtype)}{list(want.shape)}"
            )
