"""Build of the ribbonlap Python package: one CPython extension (src/_core.c) over libribbonlap.

The installed C library is found with pkg-config (``PKG_CONFIG_PATH=PREFIX/lib/pkgconfig``) or, without
it, under ``RIBBONLAP_PREFIX``; the extension records the library's folder as its run path, so that
``import ribbonlap`` needs no ``LD_LIBRARY_PATH``. Built with Debian's setuptools only::

    pip install --no-build-isolation --no-index ./python
"""
import os
import shlex
import subprocess

from setuptools import Extension, setup


def _library_flags():
    """Include and library folders of the installed libribbonlap."""
    prefix = os.environ.get("RIBBONLAP_PREFIX")
    if prefix:
        libdir = next((os.path.join(prefix, d) for d in ("lib", "lib64", "lib/x86_64-linux-gnu")
                       if os.path.exists(os.path.join(prefix, d, "libribbonlap.so"))), os.path.join(prefix, "lib"))
        return [os.path.join(prefix, "include")], [libdir]
    try:
        out = subprocess.run(["pkg-config", "--cflags-only-I", "--libs-only-L", "ribbonlap"], check=True,
                             capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        raise SystemExit("ribbonlap: libribbonlap not found: install the C library (cmake --install build "
                         "--prefix PREFIX) and set PKG_CONFIG_PATH=PREFIX/lib/pkgconfig or RIBBONLAP_PREFIX=PREFIX"
                         f" ({e})")
    flags = shlex.split(out)
    return [f[2:] for f in flags if f.startswith("-I")], [f[2:] for f in flags if f.startswith("-L")]


include_dirs, library_dirs = _library_flags()

setup(
    name="ribbonlap",
    version="0.1.0",
    description="Minimum lap time of a racing motorcycle on a 3D ribbon road (Python bindings of libribbonlap)",
    packages=["ribbonlap"],
    package_data={"ribbonlap": ["py.typed", "*.pyi"]},
    ext_modules=[
        Extension(
            "ribbonlap._core",
            sources=["src/_core.c"],
            include_dirs=include_dirs,
            library_dirs=library_dirs,
            runtime_library_dirs=library_dirs,
            libraries=["ribbonlap"],
            extra_compile_args=["-std=c11", "-Wall", "-Wextra"],
        )
    ],
    python_requires=">=3.9",
    install_requires=[],  # numpy (and, for to_pandas, pandas) from Debian: python3-numpy, python3-pandas
)
