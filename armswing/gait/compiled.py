"""The ``compiled`` build: the NLP's functions as C, compiled once, cached on disk.

The mapped NLP (one per-instant kernel looped over the instants, see
:meth:`GaitProblem.transcription`) is small enough for the C compiler, unlike
the unrolled SX graph. CasADi writes the NLP's functions (objective, constraints,
their gradient, Jacobian and Lagrangian Hessian) to C; ``cc -O1`` turns them into
a shared library, which IPOPT then calls directly.

The library is cached under a hash of the serialized NLP, the CasADi version and
the compiler flags, in ``$ARMSWING_CACHE_DIR`` (default ``~/.cache/armswing``):
a second run of the same problem pays no compiler. A file lock makes parallel
workers compile a given problem once.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from contextlib import contextmanager
from pathlib import Path

import casadi as ca

#: C compiler flags; -O1 halves the Hessian's time against -O0 for 3x the compile time
CFLAGS = ("-O1", "-fPIC", "-shared")


def cache_dir() -> Path:
    """Folder of the compiled NLP libraries (``$ARMSWING_CACHE_DIR`` or ``~/.cache/armswing``)."""
    root = os.environ.get("ARMSWING_CACHE_DIR") or Path.home() / ".cache" / "armswing"
    return Path(root)


def c_compiler() -> str | None:
    """The C compiler to use (``$CC``, else ``cc`` or ``gcc`` on the PATH), or None."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def library_key(nlp: dict) -> str:
    """Hash of everything that decides the compiled code."""
    fn = ca.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]])
    digest = hashlib.sha256()
    digest.update(fn.serialize().encode())
    digest.update(ca.__version__.encode())
    digest.update(" ".join(CFLAGS).encode())
    return digest.hexdigest()[:20]


@contextmanager
def _locked(path: Path):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def compile_nlp(nlp: dict, compiler: str, log=None) -> Path:
    """The shared library of ``nlp`` (from the cache, or compiled into it now)."""
    key = library_key(nlp)
    folder = cache_dir()
    library = folder / f"nlp_{key}.so"
    if library.exists():
        return library
    with _locked(folder / f"nlp_{key}.lock"):
        if library.exists():  # compiled by another worker meanwhile
            return library
        if log is not None:
            log(f"compiling the NLP to C once (cached in {folder}); this takes a minute or two")
        with tempfile.TemporaryDirectory(prefix="armswing-cg-") as tmp:
            solver = ca.nlpsol("gen", "ipopt", nlp, {"print_time": False})
            source = Path(tmp) / f"nlp_{key}.c"
            here = os.getcwd()
            try:
                os.chdir(tmp)  # CasADi writes the C file into the working folder
                solver.generate_dependencies(source.name)
            finally:
                os.chdir(here)
            built = Path(tmp) / library.name
            subprocess.run(
                [compiler, *CFLAGS, str(source), "-o", str(built)],
                check=True,
                capture_output=True,
            )
            tmp_target = folder / f".{library.name}.{os.getpid()}.tmp"
            shutil.copyfile(built, tmp_target)
            os.replace(tmp_target, library)
    return library


def compiled_or_none(nlp: dict, log=None) -> Path | None:
    """The compiled library, or None (with a warning) when no C compiler is found
    or the compiler fails."""
    compiler = c_compiler()
    if compiler is None:
        reason = "no C compiler was found (set CC or install gcc)"
    else:
        try:
            return compile_nlp(nlp, compiler, log)
        except (subprocess.CalledProcessError, OSError) as exc:
            stderr = getattr(exc, "stderr", b"") or b""
            reason = f"the C compiler failed ({exc}; {stderr.decode(errors='replace')[:200]})"
    warnings.warn(
        f"solver.build is 'compiled' but {reason}; falling back to the 'sx' build",
        RuntimeWarning,
        stacklevel=3,
    )
    return None
