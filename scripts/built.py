"""What an obspace build was made from, read from its own `models --json -` answer: the version,
source revision and dirty flag compiled in at build time (what made a recorded result, not the
checkout's HEAD now) and the shipped models' identities. Imported by the recording scripts
(regenerate_results.sh, benchmarks.sh, peak_memory.sh)."""
import json
import subprocess


def built(obspace_bin):
    """The binary's `models --json -` answer: "provenance" and "identities"."""
    out = subprocess.run([obspace_bin, "models", "--json", "-"], capture_output=True, text=True,
                         check=True).stdout
    return json.loads(out)


def revision_text(answer):
    """"REV" or "REV (dirty)"."""
    prov = answer["provenance"]
    return prov["revision"] + (" (dirty)" if prov["dirty"] else "")


def provenance(answer, command, model_names):
    """A provenance object for a recorded JSON made by this build with these shipped models."""
    prov, ids = answer["provenance"], answer["identities"]
    models = [{"name": n, "fnv1a64": ids[n]["model_fnv1a64"], "family": ids[n]["family"],
               "protocol": ids[n]["protocol"]} for n in model_names]
    return {"obspace_version": prov["obspace_version"], "revision": prov["revision"],
            "dirty": prov["dirty"], "command": command, "seeds": {}, "generators": [],
            "models": models}
