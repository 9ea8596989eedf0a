#!/usr/bin/env python3
"""scripts/docs_numbers.py on a made-up report: what it writes between the markers, what `check`
catches, and what it refuses. Usage: docs_numbers_test.py SOURCE_DIR"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(sys.argv.pop(1) if len(sys.argv) > 1 else ".", "scripts", "docs_numbers.py")


def report(mean=12.345):
    row = {"table": "t1", "method": "PSO", "objective": "eye", "baseline": True, "mean": mean, "worst10": -3.0,
           "std": 4.5, "time_us": 1234.56, "rel_time": 1.0, "rank": 1, "rank_kept": 0.875, "n_windows": 64,
           "n_failed": 0, "reference": {"mean": 19.8, "worst10": 15.3}, "columns": {"mean": mean, "sharpe": 0.5}}
    other = dict(row, method="GA", baseline=False, mean=None, rank=None, rank_kept=None, reference=None,
                 columns={"mean": None, "sharpe": None})
    table = {"id": "t1", "title": "Performance comparison, DFE-4", "reference_source": "paper, Table I",
             "columns": ["mean", "sharpe"], "column_headers": ["Mean (%)", "Sharpe"], "column_decimals": [2, 3],
             "generalization": [{"method": "A2C", "train_mean": 10.0, "heldout_mean": 8.25, "gap": 1.75,
                                 "epochs_to_95": 12.0, "training_windows": 2400.0}]}
    return {"format": "eqbench-report/1", "experiment": "t", "provenance": "p", "rows": [row, other],
            "tables": [table]}


class DocsNumbers(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.results = os.path.join(self.dir.name, "results")
        os.makedirs(os.path.join(self.results, "quick", "tables"))
        os.makedirs(os.path.join(self.results, "quick", "runs", "table1_dfe"))
        self.put_report(report())
        with open(os.path.join(self.results, "quick", "runs", "table1_dfe", "timing.json"), "w") as f:
            json.dump({"table": "table1_dfe", "profile": "quick", "wall_s": 125.4, "cpu_s": 230.0, "jobs": 2,
                       "resumed": False, "started": "2026-12-22T05:00:00Z", "load_start": 0.1, "load_end": 1.9,
                       "commit": "abc123", "cpu": "Test CPU", "cores": 2, "memory_gib": 24}, f)
        self.doc = os.path.join(self.dir.name, "doc.md")
        with open(self.doc, "w") as f:
            f.write("intro 1.5\n<!-- numbers: table quick/t1 -->\nold\n<!-- /numbers -->\nmiddle\n"
                    "<!-- numbers: table quick/t1 notime -->\n<!-- /numbers -->\n"
                    "<!-- numbers: generalization quick/t1 -->\n<!-- /numbers -->\n"
                    "<!-- numbers: costs quick -->\n<!-- /numbers -->\n"
                    "<!-- numbers: table standard/t1 -->\nkept\n<!-- /numbers -->\nend\n")

    def tearDown(self):
        self.dir.cleanup()

    def put_report(self, document):
        with open(os.path.join(self.results, "quick", "tables", "t.json"), "w") as f:
            json.dump(document, f)

    def run_script(self, *args):
        return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)

    def text(self):
        with open(self.doc) as f:
            return f.read()

    def test_costs_sum_tables_one_and_two_and_round_whole_seconds(self):
        os.makedirs(os.path.join(self.results, "quick", "runs", "table2_ctle_dfe"))
        with open(os.path.join(self.results, "quick", "runs", "table2_ctle_dfe", "timing.json"), "w") as f:
            json.dump({"table": "table2_ctle_dfe", "profile": "quick", "wall_s": 59.6, "cpu_s": 110.0, "jobs": 2,
                       "resumed": False, "started": "2026-12-22T05:03:00Z", "load_start": 2.5, "load_end": 0.4,
                       "commit": "abc123", "cpu": "Test CPU", "cores": 2, "memory_gib": 24}, f)
        with open(self.doc, "w") as f:
            f.write("<!-- numbers: costs quick -->\n<!-- /numbers -->\n")
        done = self.run_script("write", "--results", self.results, self.doc)
        self.assertEqual(done.returncode, 0, done.stderr)
        text = self.text()
        self.assertIn("| `table2_ctle_dfe` | 1 min 00 s | 1 min 50 s |", text)  # 59.6 s: never "60 s" or "0 min 60 s"
        self.assertIn("Tables I + II together: 3 min 05 s wall, 5 min 40 s CPU (2 min 50 s of CPU per core on 2 cores); "
                      "load average between 0.1 and 2.5", text)

    def test_write_fills_every_block_from_the_run_and_keeps_the_rest(self):
        done = self.run_script("write", "--results", self.results, self.doc)
        self.assertEqual(done.returncode, 0, done.stderr)
        text = self.text()
        self.assertTrue(text.startswith("intro 1.5\n"))
        self.assertIn("middle\n", text)
        self.assertIn("| PSO (baseline) | eye | 12.35 | -3.00 | 4.50 | 1234.6 | 1.00× | 1 | 0.88 | 0.500 | 64 | 0 | 19.8 | 15.3 |", text)
        self.assertIn("| GA | eye | — | -3.00 | 4.50 | 1234.6 | 1.00× | — | — | — | 64 | 0 | — | — |", text)
        self.assertIn("| PSO (baseline) | eye | 12.35 | -3.00 | 4.50 | 1 | 0.88 | 0.500 | 64 | 0 | 19.8 | 15.3 |", text)
        self.assertIn("| A2C | 10.00 | 8.25 | 1.75 | 12.0 | 2400 |", text)
        self.assertIn("| `table1_dfe` | 2 min 05 s | 3 min 50 s | 2 | 0.1 → 1.9 | no |", text)
        self.assertNotIn("Tables I + II together", text)  # Table II has not run
        self.assertNotIn("old\n", text)
        self.assertIn("<!-- numbers: table standard/t1 -->\nkept\n", text)  # no standard run: kept, and said
        self.assertIn("kept block table standard/t1", done.stderr)
        # An empty block without its run says so instead of staying empty.
        self.assertIn("<!-- numbers: costs quick -->\n| table |", text)
        with open(self.doc, "w") as f:
            f.write("<!-- numbers: costs standard -->\n<!-- /numbers -->\n")
        self.run_script("write", "--results", self.results, self.doc)
        self.assertIn("*(not run yet", self.text())

    def test_check_catches_a_changed_number_and_accepts_the_same_run(self):
        self.run_script("write", "--results", self.results, self.doc)
        same = self.run_script("check", "--results", self.results, "--block", "table quick/t1 notime", self.doc)
        self.assertEqual(same.returncode, 0, same.stdout)
        self.put_report(report(mean=12.355))
        changed = self.run_script("check", "--results", self.results, "--block", "table quick/t1 notime", self.doc)
        self.assertEqual(changed.returncode, 1)
        self.assertIn("-| PSO (baseline) | eye | 12.35", changed.stdout)
        self.assertIn("+| PSO (baseline) | eye | 12.36", changed.stdout)

    def test_a_file_block_holds_the_file_without_its_title(self):
        with open(os.path.join(self.results, "quick", "runs", "table1_dfe", "table3.md"), "w") as f:
            f.write("# Table III\n\n| Encoder | Silhouette |\n|---|---:|\n| ib | 0.12 |\n## Plots\n\n![x](x.png)\n")
        with open(self.doc, "a") as f:
            f.write("<!-- numbers: file quick/runs/table1_dfe/table3.md -->\n<!-- /numbers -->\n"
                    "<!-- numbers: file quick/../secret -->\n<!-- /numbers -->\n")
        done = self.run_script("write", "--results", self.results, self.doc)
        self.assertNotEqual(done.returncode, 0)  # a path out of the results folder is refused
        self.assertIn("unknown block 'file quick/../secret'", done.stderr)
        with open(self.doc) as f:
            text = f.read().replace("<!-- numbers: file quick/../secret -->\n<!-- /numbers -->\n", "")
        with open(self.doc, "w") as f:
            f.write(text)
        done = self.run_script("write", "--results", self.results, self.doc)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("<!-- numbers: file quick/runs/table1_dfe/table3.md -->\n| Encoder | Silhouette |\n|---|---:|\n"
                      "| ib | 0.12 |\n<!-- /numbers -->", self.text())

    def test_a_text_file_block_is_fenced(self):
        with open(os.path.join(self.results, "quick", "runs", "table1_dfe", "data-info.txt"), "w") as f:
            f.write("unit  pass rate\n   1      44.2%\n")
        with open(self.doc, "w") as f:
            f.write("<!-- numbers: file quick/runs/table1_dfe/data-info.txt -->\n<!-- /numbers -->\n")
        done = self.run_script("write", "--results", self.results, self.doc)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertEqual(self.text(), "<!-- numbers: file quick/runs/table1_dfe/data-info.txt -->\n```text\n"
                                      "unit  pass rate\n   1      44.2%\n```\n<!-- /numbers -->\n")

    def test_refuses_unknown_blocks_and_missing_files(self):
        with open(self.doc, "a") as f:
            f.write("<!-- numbers: tabel quick/t1 -->\n<!-- /numbers -->\n")
        before = self.text()
        bad = self.run_script("write", "--results", self.results, self.doc)
        self.assertNotEqual(bad.returncode, 0)
        self.assertIn("unknown block 'tabel quick/t1'", bad.stderr)
        self.assertEqual(self.text(), before)  # nothing half-written
        missing = self.run_script("check", "--results", self.results, "--block", "table quick/t1", "nope.md")
        self.assertNotEqual(missing.returncode, 0)
        self.assertIn("no file nope.md", missing.stderr)
        absent = self.run_script("check", "--results", self.results, "--block", "costs standard", self.doc)
        self.assertNotEqual(absent.returncode, 0)


if __name__ == "__main__":
    unittest.main()
