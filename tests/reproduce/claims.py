"""What the reproduce checks share: each claim printed as "ok" or "FAIL" and the failed ones kept, so that
a check can list them and exit 1 (check_*_claims_fail.py look for the FAIL lines)."""

failures = []


def claim(ok, text):
    print(("ok   " if ok else "FAIL ") + text)
    if not ok:
        failures.append(text)
