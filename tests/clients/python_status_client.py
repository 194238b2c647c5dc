#!/usr/bin/python3
"""GetStatus from Python, with code generated from proto/ alone by stock protoc.

Usage: python_status_client.py GENERATED_DIR ADDRESS
GENERATED_DIR holds what
  protoc -I proto --python_out=DIR --grpc_python_out=DIR \
      --plugin=protoc-gen-grpc_python=/usr/bin/grpc_python_plugin \
      proto/ubsrl/*.proto proto/ubsrl/v1/*.proto
wrote (Debian: protobuf-compiler, protobuf-compiler-grpc, python3-grpcio, python3-protobuf).
Prints the experiment id, state, env steps and actor count; exits 1 when the call fails.
"""
import sys

sys.path.insert(0, sys.argv[1])
import grpc  # noqa: E402
from ubsrl.v1 import learner_service_pb2 as pb  # noqa: E402
from ubsrl.v1 import learner_service_pb2_grpc as rpc  # noqa: E402


def main() -> int:
    with grpc.insecure_channel(sys.argv[2]) as channel:
        stub = rpc.LearnerStub(channel)
        try:
            status = stub.GetStatus(pb.GetStatusRequest(), timeout=10)
        except grpc.RpcError as error:
            print(f"GetStatus failed: {error.code()} {error.details()}", file=sys.stderr)
            return 1
    print(f"experiment {status.experiment_id} state {status.state} "
          f"env_steps {status.env_steps} actors {len(status.actors)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
