# Tests mirror common/net: the token rules and the security helpers' pure parts. TLS and the
# token over real sockets are tested end to end in tests/server/learner/learner_auth_test.cc.
ubsrl_test(common_net_token_test SOURCES token_test.cc DEPS ubsrl_net)
ubsrl_test(common_net_security_test SOURCES security_test.cc DEPS ubsrl_net)
