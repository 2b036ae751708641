"""The Python client's TLS and bearer-token arguments against a real
radish-index started with --tls_cert/--tls_key, --tls_client_ca and tokens
from RADISH_AUTH_TOKENS. Certificates are made with openssl for the test.

Run by CTest with RADISH_INDEX_BIN set.
"""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import grpc  # noqa: E402
import radish_client  # noqa: E402
from test_index_client import free_port  # noqa: E402

TOKEN = "py-test-token"

CERTS = r"""set -e
key="-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes"
openssl req -x509 $key -keyout ca.key -out ca.pem -days 1 -subj /CN=py-test-ca
openssl req -x509 $key -keyout other-ca.key -out other-ca.pem -days 1 -subj /CN=py-other-ca
openssl req $key -keyout server.key -out server.csr -subj /CN=localhost
printf 'subjectAltName=IP:127.0.0.1,DNS:localhost\nextendedKeyUsage=serverAuth\n' > server.ext
openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -out server.pem -days 1 -extfile server.ext
openssl req $key -keyout client.key -out client.csr -subj /CN=py-test-client
printf 'extendedKeyUsage=clientAuth\n' > client.ext
openssl x509 -req -in client.csr -CA ca.pem -CAkey ca.key -CAcreateserial -out client.pem -days 1 -extfile client.ext
"""


class SecurityTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="py-security-")
        subprocess.run(["/bin/sh", "-c", CERTS], cwd=cls.tmp, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cls.pem = {}
        for n in ("ca.pem", "other-ca.pem", "client.pem", "client.key"):
            with open(os.path.join(cls.tmp, n), "rb") as f:
                cls.pem[n] = f.read()
        cls.addr = "127.0.0.1:%d" % free_port()
        env = dict(os.environ, RADISH_AUTH_TOKENS="unused," + TOKEN)
        cls.log = open(os.path.join(cls.tmp, "index.log"), "wb")
        cls.proc = subprocess.Popen(
            [os.environ["RADISH_INDEX_BIN"], "--listen=" + cls.addr,
             "--metrics_listen=", "--data=" + os.path.join(cls.tmp, "data"),
             "--tls_cert=" + os.path.join(cls.tmp, "server.pem"),
             "--tls_key=" + os.path.join(cls.tmp, "server.key"),
             "--tls_client_ca=" + os.path.join(cls.tmp, "ca.pem")],
            env=env, stdout=cls.log, stderr=subprocess.STDOUT)
        creds = grpc.ssl_channel_credentials(
            cls.pem["ca.pem"], cls.pem["client.key"], cls.pem["client.pem"])
        channel = grpc.secure_channel(cls.addr, creds)
        try:
            grpc.channel_ready_future(channel).result(timeout=20)
        except grpc.FutureTimeoutError:
            raise AssertionError("radish-index did not listen (exit %r)" % cls.proc.poll())
        finally:
            channel.close()

    @classmethod
    def tearDownClass(cls):
        cls.proc.send_signal(signal.SIGTERM)
        code = cls.proc.wait(timeout=20)
        cls.log.close()
        shutil.rmtree(cls.tmp, ignore_errors=True)
        assert code == 0, "radish-index exited %r" % code

    def index(self, ca="ca.pem", client_cert=True, **kwargs):
        if client_cert:
            kwargs.update(private_key=self.pem["client.key"],
                          certificate_chain=self.pem["client.pem"])
        return radish_client.Index(self.addr, timeout_s=10,
                                   root_certificates=self.pem[ca], **kwargs)

    def test_tls_client_certificate_and_token(self):
        with self.index(token=TOKEN) as ix:
            self.assertEqual(ix.stats().count, 0)
        with self.index(token=TOKEN, server_name="localhost") as ix:
            self.assertEqual(ix.stats().count, 0)

    def test_token_from_the_environment(self):
        old = os.environ.get(radish_client.TOKEN_ENV)
        os.environ[radish_client.TOKEN_ENV] = TOKEN
        try:
            with self.index() as ix:
                self.assertEqual(ix.stats().count, 0)
        finally:
            if old is None:
                del os.environ[radish_client.TOKEN_ENV]
            else:
                os.environ[radish_client.TOKEN_ENV] = old

    def test_missing_or_wrong_token_is_unauthenticated(self):
        saved = os.environ.pop(radish_client.TOKEN_ENV, None)
        try:
            for token in (None, "wrong"):
                with self.index(token=token) as ix:
                    with self.assertRaises(grpc.RpcError) as caught:
                        ix.stats()
                    self.assertEqual(caught.exception.code(),
                                     grpc.StatusCode.UNAUTHENTICATED)
                    with self.assertRaises(grpc.RpcError) as caught:
                        list(ix.search(id="x", k=3))
                    self.assertEqual(caught.exception.code(),
                                     grpc.StatusCode.UNAUTHENTICATED)
        finally:
            if saved is not None:
                os.environ[radish_client.TOKEN_ENV] = saved

    def test_wrong_ca_plaintext_and_no_client_certificate_fail(self):
        for ix in (self.index(ca="other-ca.pem", token=TOKEN),
                   self.index(client_cert=False, token=TOKEN),
                   radish_client.Index(self.addr, timeout_s=5, token=TOKEN)):
            with ix:
                with self.assertRaises(grpc.RpcError) as caught:
                    ix.stats()
                self.assertEqual(caught.exception.code(), grpc.StatusCode.UNAVAILABLE)

    def test_bad_argument_combinations(self):
        with self.assertRaises(ValueError):
            radish_client.Index(self.addr, private_key=b"k")
        with self.assertRaises(ValueError):
            radish_client.Index(self.addr, server_name="localhost")


if __name__ == "__main__":
    unittest.main()
