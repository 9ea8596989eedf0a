"""`cmake --install` puts a working eqbench package under the prefix, importable without the build tree."""
import os
import subprocess
import sys

from conftest import BUILD_DIR


def test_the_installed_package_imports_and_computes_an_eye(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", BUILD_DIR, "--prefix", str(prefix), "--component", "python"], check=True,
                   capture_output=True)
    site = prefix / "lib" / "python3" / "dist-packages"
    assert (site / "eqbench" / "__init__.py").is_file() and (site / "eqbench" / "env.py").is_file()
    environment = dict(os.environ, PYTHONPATH=str(site))
    code = ("import numpy as np, eqbench\n"
            "t = np.arange(10000) * 10.0\n"
            "w = np.where(np.sin(2 * np.pi * t / 312.5) > 0, 0.2, -0.2).astype(np.float32)\n"
            "print(eqbench.__file__)\n"
            "print(eqbench.eye(w).mask_pass)\n")
    result = subprocess.run([sys.executable, "-c", code], env=environment, capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    installed, mask_pass = result.stdout.split()
    assert installed.startswith(str(site))
    assert mask_pass == "True"
