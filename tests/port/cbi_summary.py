"""The `summary:` lines the CAN programs print at exit (iwpgpe-cbi-controller,
iwpgpe-virtual-cbi), as one dict of key -> value strings. Shared by the
tests that run those programs (process_seam.py, cbi_resume_done.py); Python
finds it beside them (a script's own folder is first on sys.path)."""


def summary(text):
    out = {}
    for line in text.splitlines():
        if line.startswith("summary:"):
            for kv in line[len("summary:"):].split():
                k, _, v = kv.partition("=")
                out[k] = v
    return out
