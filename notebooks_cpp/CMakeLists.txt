# notebooks_cpp
