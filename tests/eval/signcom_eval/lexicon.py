"""The real lexicon the kit scores against: the [[lexicon]] rows of a corpus file (sign.mt index.csv
layout, as dbtool reads them), each gloss with its source .pose file."""
import csv
import tomllib
from dataclasses import dataclass
from pathlib import Path


@dataclass
class Entry:
    gloss: str
    pose: Path         # the source .pose file
    letter: bool       # a fingerspelled letter (the fingerspelling folder) rather than a sign
    packed: bool       # in the pack (False: left out by `exclude`, the player spells another letter)


def read_lexicon(corpus_toml):
    """Entries of every [[lexicon]] row of `corpus_toml`, in the index files' order."""
    corpus_toml = Path(corpus_toml)
    doc = tomllib.loads(corpus_toml.read_text())
    out = []
    for row in doc.get("lexicon", []):
        folder = corpus_toml.parent / row["dir"]
        excluded = set(row.get("exclude", []))
        letters = "fingerspelling" in row["dir"]
        with open(folder / "index.csv", newline="") as f:
            for line, rec in enumerate(csv.DictReader(f), start=2):
                gloss = rec["glosses"].strip().upper()
                if not gloss:
                    raise ValueError(f"{folder / 'index.csv'}:{line}: empty glosses field")
                out.append(Entry(gloss, folder / rec["path"], letters, gloss not in excluded))
    return out
