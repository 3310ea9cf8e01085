#!/nonexistent/interpreter
# An executable whose interpreter does not exist: exec fails (ENOENT).
