# Placeholder scenario for the launcher tests: the launcher only checks that it exists
# and passes its absolute path on (--scenario).
name: launcher_test
