# mapg's example programs. Each links only mapg::mapg (and its own adapter's dependency, if any).

# The train program draws its learning curve with this interpreter (it needs matplotlib). Debian's
# python3-matplotlib lives with /usr/bin/python3, which need not be the python3 first on PATH.
set(MAPG_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python interpreter with matplotlib, used by the train example")

add_executable(train train.cpp)
target_link_libraries(train PRIVATE mapg::mapg mapg_project_options)
target_compile_definitions(train PRIVATE
  MAPG_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_learning_curve.py"
  MAPG_PYTHON="${MAPG_PYTHON}")

# The README's usage example, kept identical to the README by the readme.example test.
add_executable(quickstart quickstart.cpp)
target_link_libraries(quickstart PRIVATE mapg::mapg mapg_project_options)
