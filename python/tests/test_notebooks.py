"""The notebooks in examples/notebooks run from start to end (nbclient, Debian's
python3-nbclient and python3-ipykernel), so they cannot rot. Skipped, saying so, when
nbclient or ipykernel is not installed."""
import glob
import os
import unittest
from unittest import mock

from support import SOURCE, temp_dir

NOTEBOOKS = sorted(glob.glob(os.path.join(SOURCE, "examples", "notebooks", "*.ipynb")))


class NotebookTest(unittest.TestCase):
    def test_every_notebook_runs(self):
        try:
            import nbclient
            import nbformat
            import ipykernel  # noqa: F401
        except ImportError as e:
            self.skipTest(f"notebooks not executed: {e.name} is not installed (python3-nbclient, python3-ipykernel)")
        self.assertEqual(len(NOTEBOOKS), 4)
        # The studies' default output folders (temporary) go where this test cleans up.
        with mock.patch.dict(os.environ, {"TMPDIR": temp_dir(self)}):
            self.run_all(nbclient, nbformat)

    def run_all(self, nbclient, nbformat):
        for path in NOTEBOOKS:
            with self.subTest(notebook=os.path.basename(path)):
                nb = nbformat.read(path, as_version=4)
                client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                                 resources={"metadata": {"path": os.path.dirname(path)}})
                client.execute()
                images = sum(1 for c in nb.cells if c.cell_type == "code"
                             for o in c.get("outputs", []) if "image/png" in o.get("data", {}))
                self.assertGreater(images, 0, "a notebook draws its figures")


if __name__ == "__main__":
    unittest.main()
