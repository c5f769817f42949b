"""Make foxglove-sdk report a full outbox, in a fresh process (its throttle is per process).

A server on 127.0.0.1 (any port, a backlog of BACKLOG messages) with one JSON
channel; a client that subscribes and never reads (its receive buffer 4 kB);
messages are logged until the SDK's first full-outbox report, then MORE more,
each SIZE incompressible bytes.  Prints JSON: every record of the SDK's loggers
(logger, level, text), what :class:`squeal_ros.io.foxglove_log.SdkLog` made of
them, the client's address, the messages logged after the first report and an
upper bound of the bytes the two sockets' kernel buffers can hold.
"""
import base64
import json
import logging
import os
import socket
import sys
import time
from importlib.metadata import version

import foxglove

from squeal_ros.io.foxglove_log import SDK_LOGGERS, SdkLog

from foxglove_ws_client import stalled_client

BACKLOG = 16
SIZE = 64 * 1024
MORE = 400


class Recorder(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.records = []

    def emit(self, record):
        self.records.append((record.name, record.levelname, record.getMessage()))


def main() -> None:
    recorder = Recorder()
    seen = {'outbox_full': [], 'warn': []}
    sdk = SdkLog(seen['outbox_full'].append, seen['warn'].append)
    sdk.install()
    for name in SDK_LOGGERS:
        logging.getLogger(name).addHandler(recorder)
    ctx = foxglove.Context()
    channel = foxglove.Channel('/probe', message_encoding='json', context=ctx)
    server = foxglove.start_server(host='127.0.0.1', port=0, context=ctx,
                                   message_backlog_size=BACKLOG)
    client = stalled_client('127.0.0.1', server.port, [channel.id()])
    deadline = time.monotonic() + 10
    while not channel.has_sinks() and time.monotonic() < deadline:
        time.sleep(0.01)
    payload = json.dumps({'x': base64.b64encode(os.urandom(SIZE * 3 // 4)).decode()}).encode()
    while not seen['outbox_full'] and time.monotonic() < deadline:
        channel.log(payload)
    for _ in range(MORE):
        channel.log(payload)
    time.sleep(0.5)                       # let the SDK's writer act on the last ones
    with open('/proc/sys/net/ipv4/tcp_wmem') as fh:
        wmem_max = int(fh.read().split()[2])
    kernel = wmem_max + client.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF)
    print(json.dumps({'records': recorder.records, 'outbox_full': seen['outbox_full'],
                      'warn': seen['warn'], 'client': '{}:{:d}'.format(*client.getsockname()),
                      'still_subscribed': channel.has_sinks(), 'after_report': MORE,
                      'message_bytes': len(payload), 'backlog': BACKLOG,
                      'kernel_bytes': kernel, 'foxglove_sdk': version('foxglove-sdk')}))
    client.close()
    server.stop()
    sdk.remove()


if __name__ == '__main__':
    sys.exit(main())
