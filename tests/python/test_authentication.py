"""handarm.authentication: the run's MAC in Python, the same bytes as the C++ side (the known answer of
tests/test_message_authentication.cpp), and key files as handarm-run writes and refuses them."""
import os
import subprocess

import pytest

from handarm import authentication

RUN = os.environ["HANDARM_RUN"]
KEY = bytes(range(32))


def test_the_tag_is_the_one_the_cpp_side_computes():
    assert authentication.tag(KEY, "RUN_STATE", b"abc", 0x0102030405060708, 1).hex() == \
        "6a84c8fec493fe0d0cc749df0dde476a35bb229b2df5db5cb70754ce5aaed802"


def test_a_signed_message_is_taken_once_and_no_changed_byte_passes():
    signer, verifier = authentication.Signer(KEY), authentication.Verifier(KEY)
    first = signer.sign("RUN_STATE", b"a joint state")
    assert len(first) == len(b"a joint state") + authentication.TRAILER_BYTES
    assert verifier.verify("RUN_STATE", first) == b"a joint state"
    assert verifier.verify("RUN_STATE", first) is None  # a replay
    second = signer.sign("RUN_STATE", b"the next")
    for byte in range(len(second)):
        changed = bytearray(second)
        changed[byte] ^= 1
        assert verifier.verify("RUN_STATE", bytes(changed)) is None, byte
    assert verifier.verify("RUN_COMMAND", second) is None  # the channel is signed
    assert authentication.Verifier(bytes(32)).verify("RUN_STATE", second) is None  # another key
    assert verifier.verify("RUN_STATE", second) == b"the next"


def test_a_key_file_of_handarm_run_key_reads_back_and_a_readable_one_is_refused(tmp_path):
    path = str(tmp_path / "lab.key")
    done = subprocess.run([RUN, "key", path], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert os.stat(path).st_mode & 0o777 == 0o600
    key = authentication.read_key_file(path)
    assert len(key) == 32 and open(path).read().strip() == key.hex()
    again = subprocess.run([RUN, "key", path], capture_output=True, text=True)
    assert again.returncode == 2
    assert again.stderr == (f"handarm-run: {path}: exists already (a key file is never overwritten: remove it, "
                            "or give another name)\n")
    os.chmod(path, 0o640)
    with pytest.raises(ValueError, match=r"may be read or written by other users \(mode 0640\): chmod 600"):
        authentication.read_key_file(path)
    os.chmod(path, 0o600)
    with open(path, "w") as file:
        file.write("not a key\n")
    with pytest.raises(ValueError, match="a key file holds 64 hex digits"):
        authentication.read_key_file(path)
