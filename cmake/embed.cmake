# ftquad_embed(TARGET FILE SYMBOL): the text of FILE (a style sheet, a table of figures) in
# TARGET as `constexpr char SYMBOL[]`, from the header "embedded/<file name, . as _>.h"
# (report.css: report_css.h) that this writes into the build folder at configure time;
# editing FILE makes CMake write it again.
function(ftquad_embed target file symbol)
  get_filename_component(name ${file} NAME)
  string(REPLACE "." "_" name ${name})
  file(READ ${file} EMBED_TEXT)
  set(EMBED_FILE ${file})
  set(EMBED_SYMBOL ${symbol})
  configure_file(${CMAKE_CURRENT_FUNCTION_LIST_DIR}/embedded.h.in ${CMAKE_BINARY_DIR}/embedded/${name}.h @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  target_include_directories(${target} PRIVATE ${CMAKE_BINARY_DIR})
endfunction()

# The report's style sheet and the paper's figures, for a target compiling eval/report_*.cpp.
function(ftquad_embed_report_data target root)
  ftquad_embed(${target} ${root}/src/ftquad/eval/report.css kReportCss)
  ftquad_embed(${target} ${root}/src/ftquad/eval/paper_figures.json kPaperFigures)
endfunction()
