#include "Observers.h"

#include <vtkAlgorithm.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <unistd.h>

namespace voxeltet
{
ProgressBar::ProgressBar()
  : Terminal(isatty(fileno(stderr)) != 0)
{
}

void ProgressBar::Watch(vtkAlgorithm* algorithm)
{
  algorithm->AddObserver(vtkCommand::StartEvent, this);
  algorithm->AddObserver(vtkCommand::ProgressEvent, this);
  algorithm->AddObserver(vtkCommand::EndEvent, this);
}

void ProgressBar::Execute(vtkObject* caller, unsigned long event, void* callData)
{
  auto* algorithm = vtkAlgorithm::SafeDownCast(caller);
  if (this->Quiet || !algorithm)
  {
    return;
  }
  if (event == vtkCommand::StartEvent)
  {
    this->LastPercent = -1;
    this->Start = std::chrono::steady_clock::now();
    this->Draw(0.0, "", false);
  }
  else if (event == vtkCommand::ProgressEvent && callData)
  {
    this->Draw(*static_cast<double*>(callData), algorithm->GetProgressText(), false);
  }
  else if (event == vtkCommand::EndEvent)
  {
    this->Draw(1.0, "done", true);
  }
}

void ProgressBar::Draw(double fraction, const char* phase, bool final)
{
  constexpr int width = 30;
  const int percent = static_cast<int>(100.0 * std::min(1.0, std::max(0.0, fraction)));
  // Off a terminal, only every 10 % (and the end) so that logs stay short.
  const int step = this->Terminal ? 1 : 10;
  const bool repeated = this->LastPercent >= 0 && percent / step == this->LastPercent / step;
  if (repeated && (!final || !this->Terminal))
  {
    return;
  }
  this->LastPercent = percent;
  const int filled = percent * width / 100;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(width - filled), '.');
  const double elapsed =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - this->Start).count();
  char timing[64] = "";
  if (final)
  {
    std::snprintf(timing, sizeof(timing), " %.1f s", elapsed);
  }
  else if (elapsed >= 2.0 && fraction >= 0.05)
  {
    std::snprintf(timing,
      sizeof(timing),
      " %.0f s, ~%.0f s left",
      elapsed,
      elapsed * (1.0 - fraction) / fraction);
  }
  char line[256];
  std::snprintf(line,
    sizeof(line),
    "%s [%s] %3d%% %-36.36s%-20s",
    this->Label.c_str(),
    bar.c_str(),
    percent,
    phase ? phase : "",
    timing);
  std::cerr << (this->Terminal ? "\r" : "") << line << (this->Terminal && !final ? "" : "\n")
            << std::flush;
}

std::string CleanVTKMessage(const char* text)
{
  std::string s = text ? text : "";
  // vtkOutputWindowDisplay*Text puts "ERROR: In <file>, line <n>\n" before the message.
  if (s.rfind("ERROR: In ", 0) == 0 || s.rfind("Warning: In ", 0) == 0)
  {
    const auto newline = s.find('\n');
    s = newline == std::string::npos ? s : s.substr(newline + 1);
  }
  // The object description "vtkClass (0x1234): ".
  if (s.rfind("vtk", 0) == 0)
  {
    const auto colon = s.find("): ");
    s = colon == std::string::npos ? s : s.substr(colon + 3);
  }
  while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
  {
    s.pop_back();
  }
  return s;
}

void MessageWindow::DisplayText(const char* text)
{
  std::cerr << (text ? text : "") << std::flush;
}

void MessageWindow::DisplayErrorText(const char* text)
{
  const std::string message = CleanVTKMessage(text);
  if (message.find("returned failure for request") != std::string::npos)
  {
    return;
  }
  if (this->FirstError.empty())
  {
    this->FirstError = message;
  }
  if (!this->QuietErrors)
  {
    std::cerr << "voxeltet: error: " << message << "\n";
  }
}

void MessageWindow::DisplayWarningText(const char* text)
{
  std::cerr << "voxeltet: warning: " << CleanVTKMessage(text) << "\n";
}

void MessageWindow::DisplayGenericWarningText(const char* text)
{
  this->DisplayWarningText(text);
}
} // namespace voxeltet
